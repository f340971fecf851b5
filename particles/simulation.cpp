// DEM step loop. Per step (one OpenMP region per advance call, two barriers per step, SpinBarrier):
//   1. each thread applies the pending contact kicks dt·F/m to its own particle range (pairs in
//      global list order → identical sums for any thread count), then integrates that range:
//      half drift, exact OU step v ← c v + (1−c)(v_tray + g sinθ τ) + σ ξ, half drift, walls;
//   2. (if two grains may have moved closer by more than the skin since the last build; see
//      Drift) each thread filters its part of the list again from its outer list (outer skin;
//      NeighbourList), or, when the grains have moved too far for the outer list since the last
//      cell rebuild (update_due), the threads re-sort by cell and rebuild both lists (each thread
//      assigns the cells of its grains, one counting-sorts; the gather into the new order and the
//      pair search are split over the threads). Only the re-sorts change the order of the sums:
//      they come at steps set by the trajectory alone; the refilters change no result;
//   3. each thread tests its contiguous chunk of the pair list branch-free, then computes forces
//      for the touching pairs only (≈0.1 per grain in the caged state) into its own buffer.
// Stored velocities are the post-OU ones; v(t) = v + (dt/2)·F/m (the pending half kick).
// One thread on a large tray (≥ 5·10⁴ grains; GRANMIX_SKEW) runs the same steps in time-skewed
// blocks instead: several steps per pass over cache-sized tiles of cell columns, the same
// operations per grain in the same order, so the same results bit for bit (see Skew).
#include "particles/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <utility>

#include "particles/grain_array.hpp"
#include "particles/initial_state.hpp"
#include "particles/kernel_clones.hpp"
#include "particles/neighbour_list.hpp"
#include "particles/pair_simd.hpp"
#include "particles/philox.hpp"
#include "particles/philox_block.hpp"
#include "particles/spin_barrier.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <x86intrin.h>
#endif

// The hand-written distance tests (touching_avx512, touching_avx2; see pair_simd.hpp) are chosen
// at run time from the CPU (choose_pair_kernel).

namespace granmix {

namespace {
enum Noise { kNoNoise = 0, kUniform = 1, kGaussian = 2 };

// A cheap clock for the load balance (only ratios between threads are used): the TSC, constant
// rate on current x86-64, ≈ 10 ns a read against ≈ 25 ns for omp_get_wtime. Busy times matter
// only to the balance between two threads or more, so a team of one reads no clock.
inline std::uint64_t busy_clock(int T) {
  if (T <= 1) return 0;
#if defined(__x86_64__) && defined(__GNUC__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(omp_get_wtime() * 1e9);
#endif
}

// The distance test of the listed pairs [k0, k1) and the touching ones' members and separations,
// in increasing pair order, into out (which has room for k1 − k0 + 8). The same IEEE operations
// in the same order as the portable loop in forces, so the touching set and the separations are
// the same. Each grain's (x, y) is one 16-byte load from the interleaved copy XY; the touching
// lanes are packed by compresses (AVX-512) or a table of lane orders (AVX2). The portable loop's
// byte per pair and scan took ≈ 18 instructions per pair in the sheared Fig. 1a state.
#if GRANMIX_X86_DISPATCH
// The touching pairs' members and separations, in increasing pair order: what the distance test
// has in registers already, so the force loop reads them contiguously instead of going back
// through the list to the positions (sheared Fig. 1a state: 0.5 touching pairs per grain, the
// force loop's 16 scattered loads per pair were a third of a step; it now has 9).
struct TouchingOut {
  std::int32_t* __restrict i;
  std::int32_t* __restrict j;
  double* __restrict dx;
  double* __restrict dy;
};

// The pairs [k, k1) one by one (the kernels' last few), appending to out[0, nt). SH null: no
// shifts (all zero; + 0.0 is still added, as it was, so that the separations are the same bits).
inline std::size_t touching_rest(const std::int32_t* __restrict PI, const std::int32_t* __restrict PJ,
                                 const double* __restrict SH, const double* __restrict RC2,
                                 const double* __restrict XY, std::size_t k, std::size_t k1,
                                 const TouchingOut& out, std::size_t nt) {
  for (; k < k1; ++k) {
    const std::int32_t i = PI[k], j = PJ[k];
    const double dx = XY[2 * i] - XY[2 * j] + (SH ? SH[k] : 0.0), dy = XY[2 * i + 1] - XY[2 * j + 1];
    out.i[nt] = i;
    out.j[nt] = j;
    out.dx[nt] = dx;
    out.dy[nt] = dy;
    nt += dx * dx + dy * dy < RC2[k];
  }
  return nt;
}

// Eight pairs per round: each grain's (x, y) is one 16-byte load from the interleaved copy XY
// (hardware gathers ran at 2.0 ns per pair here, slower than the portable loop's 1.35–1.6;
// these loads: 0.76–0.94, measured on the sheared Fig. 1a state's list). Shift false: the pairs'
// shifts are all zero and not read (SH may be null; the time-skewed blocks' slabs off the seam).
template <bool Shift>
__attribute__((target("avx512f,avx512vl,avx512dq"))) std::size_t touching_avx512(
    const std::int32_t* __restrict PI, const std::int32_t* __restrict PJ, const double* __restrict SH,
    const double* __restrict RC2, const double* __restrict XY, std::size_t k0, std::size_t k1,
    const TouchingOut& out) {
  // Local copies: through the reference GCC reloaded the four pointers after every store.
  std::int32_t* __restrict OI = out.i;
  std::int32_t* __restrict OJ = out.j;
  double* __restrict ODX = out.dx;
  double* __restrict ODY = out.dy;
  std::size_t nt = 0, k = k0;
  for (; k + 8 <= k1; k += 8) {
    const Separations8 sep =
        separations8(XY, PI + k, PJ + k, Shift ? _mm512_loadu_pd(SH + k) : _mm512_setzero_pd());
    const __mmask8 hit = _mm512_cmp_pd_mask(sep.r2, _mm512_loadu_pd(RC2 + k), _CMP_LT_OQ);
    // Register compresses and full stores (a compress straight to memory is microcoded on AMD).
    const __m256i pi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(PI + k));
    const __m256i pj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(PJ + k));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(OI + nt), _mm256_maskz_compress_epi32(hit, pi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(OJ + nt), _mm256_maskz_compress_epi32(hit, pj));
    _mm512_storeu_pd(ODX + nt, _mm512_maskz_compress_pd(hit, sep.dx));
    _mm512_storeu_pd(ODY + nt, _mm512_maskz_compress_pd(hit, sep.dy));
    nt += static_cast<std::size_t>(__builtin_popcount(hit));
  }
  return touching_rest(PI, PJ, Shift ? SH : nullptr, RC2, XY, k, k1, out, nt);
}

// Eight grains' values base[idx[0 … 7]] in one register (scalar loads and inserts: hardware
// gathers ran slower on this CPU, see load4).
__attribute__((target("avx512f,avx512vl,avx512dq"), always_inline)) inline __m512d gather8(
    const double* __restrict base, const std::int32_t* __restrict idx) {
  const auto two = [&](int l) { return _mm_loadh_pd(_mm_load_sd(base + idx[l]), base + idx[l + 1]); };
  const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(two(0)), two(2), 1);
  const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(two(4)), two(6), 1);
  return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
}

// The same for 32-bit integers.
__attribute__((target("avx512f,avx512vl,avx512dq"), always_inline)) inline __m256i gather8i(
    const std::int32_t* __restrict base, const std::int32_t* __restrict idx) {
  return _mm256_setr_epi32(base[idx[0]], base[idx[1]], base[idx[2]], base[idx[3]], base[idx[4]], base[idx[5]],
                           base[idx[6]], base[idx[7]]);
}

// What contact_forces_avx512 needs besides the touching pairs.
struct ContactIn {
  const double* __restrict vx;
  const double* __restrict vy;
  const std::int32_t* __restrict sp;
  // Per species pair a·ns + b (ns² ≤ 16; each table has 16 entries, zero-padded):
  const double* __restrict damp;  // γ_n m_red
  const double* __restrict rsum;  // R_a + R_b
  const double* __restrict rmin;  // min(R_a, R_b)
  int ns;
  double kn;
  bool clip;
};

// GCC 12 warns about the _mm512_undefined_pd() inside its own sqrt, min and max intrinsics.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// One round of contact_forces_avx512: pairs q … q + 7 (the lanes of `valid`), members ti, tj,
// separations dx, dy; forces to FX, FY (valid lanes); bad: the last runaway pair, if any.
struct ContactTables {
  __m512d damp_lo, damp_hi, rsum_lo, rsum_hi, rmin_lo, rmin_hi;
};
__attribute__((target("avx512f,avx512vl,avx512dq"), always_inline)) inline void contact_round8(
    const ContactIn& in, const ContactTables& tb, std::size_t q, const std::int32_t* __restrict ti,
    const std::int32_t* __restrict tj, __m512d dx, __m512d dy, __mmask8 valid, double* __restrict FX,
    double* __restrict FY, std::int32_t& bad) {
  const __m256i ns = _mm256_set1_epi32(in.ns);
  const __m512d kn = _mm512_set1_pd(in.kn), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d dvx = _mm512_sub_pd(gather8(in.vx, ti), gather8(in.vx, tj));
  const __m512d dvy = _mm512_sub_pd(gather8(in.vy, ti), gather8(in.vy, tj));
  const __m256i si = gather8i(in.sp, ti), sj = gather8i(in.sp, tj);
  const __m512i pair = _mm512_cvtepi32_epi64(_mm256_add_epi32(_mm256_mullo_epi32(si, ns), sj));
  const __m512d d = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)));
  const __m512d delta = _mm512_sub_pd(_mm512_permutex2var_pd(tb.rsum_lo, pair, tb.rsum_hi), d);
  const __mmask8 positive = _mm512_cmp_pd_mask(d, zero, _CMP_GT_OQ);
  const __m512d rm = _mm512_permutex2var_pd(tb.rmin_lo, pair, tb.rmin_hi);
  const __mmask8 runaway =
      (_mm512_cmp_pd_mask(delta, rm, _CMP_GT_OQ) | static_cast<__mmask8>(~positive)) & valid;
  if (runaway) bad = static_cast<std::int32_t>(q) + 31 - __builtin_clz(static_cast<unsigned>(runaway));
  const __m512d inv_d = _mm512_maskz_div_pd(positive, one, d);
  const __m512d nx = _mm512_mul_pd(dx, inv_d), ny = _mm512_mul_pd(dy, inv_d);
  const __m512d vn = _mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny));
  const __m512d dmp = _mm512_permutex2var_pd(tb.damp_lo, pair, tb.damp_hi);
  __m512d fn = _mm512_sub_pd(_mm512_mul_pd(kn, delta), _mm512_mul_pd(dmp, vn));
  if (in.clip) fn = _mm512_max_pd(zero, fn);  // std::max(fn, 0.0): fn unless fn < 0 (−0, NaN kept)
  _mm512_mask_storeu_pd(FX + q, valid, _mm512_mul_pd(fn, nx));
  _mm512_mask_storeu_pd(FY + q, valid, _mm512_mul_pd(fn, ny));
}

// The force loop of contact_forces<true, Clip> for grains that all have their species' radius and
// mass, for the touching pairs [0, nt), eight per round (the last round masked: the compiler's
// loop for a last few pairs per call took 1 % of a time-skewed step, which calls this once per
// run of slabs). R_i + R_j,
// min(R_i, R_j) and the damping are lookups by species pair in registers (R_a + R_b is the sum the
// compiler's loop forms from R[i] and R[j]): three of the loop's nine gathers (8 scalar loads and
// inserts each in GCC's code) fewer. The same IEEE operations otherwise, in the same order: the
// same forces bit for bit. Returns the last runaway pair (δ > min(R_i, R_j) or d = 0), or −1.
__attribute__((target("avx512f,avx512vl,avx512dq"))) std::int32_t contact_forces_avx512(
    const std::int32_t* __restrict TI, const std::int32_t* __restrict TJ, const double* __restrict DX,
    const double* __restrict DY, double* __restrict FX, double* __restrict FY, std::size_t nt,
    const ContactIn& in) {
  // (Loaded straight from the padded tables: a local copy cost a 384-byte memset per call, which
  // the time-skewed blocks make once per slab and step.)
  const ContactTables tb{_mm512_loadu_pd(in.damp), _mm512_loadu_pd(in.damp + 8),
                         _mm512_loadu_pd(in.rsum), _mm512_loadu_pd(in.rsum + 8),
                         _mm512_loadu_pd(in.rmin), _mm512_loadu_pd(in.rmin + 8)};
  std::int32_t bad = -1;
  std::size_t q = 0;
  for (; q + 8 <= nt; q += 8)
    contact_round8(in, tb, q, TI + q, TJ + q, _mm512_loadu_pd(DX + q), _mm512_loadu_pd(DY + q), 0xff, FX, FY,
                   bad);
  if (q < nt) {  // the last pairs; the other lanes read grain 0 and a zero separation
    const __mmask8 valid = static_cast<__mmask8>((1u << (nt - q)) - 1);
    alignas(32) std::int32_t ti[8] = {}, tj[8] = {};
    std::copy(TI + q, TI + nt, ti);
    std::copy(TJ + q, TJ + nt, tj);
    contact_round8(in, tb, q, ti, tj, _mm512_maskz_loadu_pd(valid, DX + q),
                   _mm512_maskz_loadu_pd(valid, DY + q), valid, FX, FY, bad);
  }
  return bad;
}
#pragma GCC diagnostic pop

// Two grains' (x, y) in one register.
__attribute__((target("avx2"), always_inline)) inline __m256d load2(const double* __restrict XY, std::int32_t a,
                                                                      std::int32_t b) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(a))),
                              _mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(b)), 1);
}

// The same with AVX2, four pairs per round; the touching lanes by a table of lane orders.
__attribute__((target("avx2"))) std::size_t touching_avx2(
    const std::int32_t* __restrict PI, const std::int32_t* __restrict PJ, const double* __restrict SH,
    const double* __restrict RC2, const double* __restrict XY, std::size_t k0, std::size_t k1,
    const TouchingOut& out) {
  std::int32_t* __restrict OI = out.i;
  std::int32_t* __restrict OJ = out.j;
  double* __restrict ODX = out.dx;
  double* __restrict ODY = out.dy;
  // For each 4-bit mask of touching lanes, those lanes in increasing order (then padding), as
  // 32-bit lanes of the 4 indices and as pairs of 32-bit halves of the 4 doubles.
  alignas(16) static const std::int32_t lanes[16][4] = {
      {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0}, {0, 1, 2, 0},
      {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
  alignas(32) static const auto halves = [] {
    std::array<std::array<std::int32_t, 8>, 16> h{};
    for (int m = 0; m < 16; ++m)
      for (int q = 0; q < 4; ++q) {
        h[m][2 * q] = 2 * lanes[m][q];
        h[m][2 * q + 1] = 2 * lanes[m][q] + 1;
      }
    return h;
  }();
  std::size_t nt = 0, k = k0;
  for (; k + 4 <= k1; k += 4) {
    const std::int32_t* pi = PI + k;
    const std::int32_t* pj = PJ + k;
    const __m256d d0 = _mm256_sub_pd(load2(XY, pi[0], pi[1]), load2(XY, pj[0], pj[1]));  // Δx0 Δy0 Δx1 Δy1
    const __m256d d1 = _mm256_sub_pd(load2(XY, pi[2], pi[3]), load2(XY, pj[2], pj[3]));  // Δx2 Δy2 Δx3 Δy3
    const __m256d dx = _mm256_add_pd(_mm256_permute4x64_pd(_mm256_unpacklo_pd(d0, d1), 0xD8), _mm256_loadu_pd(SH + k));
    const __m256d dy = _mm256_permute4x64_pd(_mm256_unpackhi_pd(d0, d1), 0xD8);
    const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const int hit = _mm256_movemask_pd(_mm256_cmp_pd(r2, _mm256_loadu_pd(RC2 + k), _CMP_LT_OQ));
    const __m128i order = _mm_load_si128(reinterpret_cast<const __m128i*>(lanes[hit]));
    const __m256i order2 = _mm256_load_si256(reinterpret_cast<const __m256i*>(halves[hit].data()));
    const __m128 ii = _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pi)));
    const __m128 jj = _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pj)));
    _mm_storeu_ps(reinterpret_cast<float*>(OI + nt), _mm_permutevar_ps(ii, order));
    _mm_storeu_ps(reinterpret_cast<float*>(OJ + nt), _mm_permutevar_ps(jj, order));
    const __m256 dx_packed = _mm256_permutevar8x32_ps(_mm256_castpd_ps(dx), order2);
    const __m256 dy_packed = _mm256_permutevar8x32_ps(_mm256_castpd_ps(dy), order2);
    _mm256_storeu_ps(reinterpret_cast<float*>(ODX + nt), dx_packed);
    _mm256_storeu_ps(reinterpret_cast<float*>(ODY + nt), dy_packed);
    nt += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(hit)));
  }
  return touching_rest(PI, PJ, SH, RC2, XY, k, k1, out, nt);
}
#endif

// Appends base + q for every q in [0, len) with flags[q] set, in increasing order, to out from
// index nt; returns the new count. Zeroes the 8 bytes after flags[len) (they must exist) and skips
// 8 flags per zero word: few are set (touching pairs, pairs across a range boundary), and a loop
// carrying its store index from one flag to the next cost 5 % of a 2-thread step.
inline std::size_t list_flagged(std::uint8_t* __restrict flags, std::size_t len, std::size_t base,
                                std::int32_t* __restrict out, std::size_t nt) {
  std::memset(flags + len, 0, 8);
  for (std::size_t q0 = 0; q0 < len; q0 += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + q0, 8);
    if (word == 0) continue;
    for (std::size_t q = q0; q < q0 + 8; ++q) {
      out[nt] = static_cast<std::int32_t>(base + q);
      nt += flags[q];
    }
  }
  return nt;
}

// The distance-test kernels.
enum PairKernel { kPortable = 0, kAvx2 = 1, kAvx512 = 2 };

// The fastest distance-test kernel this CPU runs, or the one GRANMIX_PAIR_KERNEL names (one the CPU
// lacks falls back to the portable loop: the results are the same).
int choose_pair_kernel() {
  const char* env = std::getenv("GRANMIX_PAIR_KERNEL");
  const std::string want = env ? env : "";
  if (!want.empty() && want != "portable" && want != "avx2" && want != "avx512")
    throw std::invalid_argument("GRANMIX_PAIR_KERNEL = '" + want + "': expected portable, avx2 or avx512");
#if GRANMIX_X86_DISPATCH
  const bool has512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                      __builtin_cpu_supports("avx512dq");
  const bool has2 = __builtin_cpu_supports("avx2");
  if (want.empty()) return has512 ? kAvx512 : has2 ? kAvx2 : kPortable;
  if (want == "avx512" && has512) return kAvx512;
  if (want == "avx2" && has2) return kAvx2;
#endif
  return kPortable;
}
}  // namespace

struct Simulation::Impl {
  DemParams p;
  std::vector<std::string> names;
  int ns = 0;
  std::size_t n = 0;
  int nthreads = 1;
  int active_threads = 1;  // threads the last parallel region really got (sizes the contact buffers)
  int thread_limit = 0;    // limit_threads: the team asked of the next advance calls (0: nthreads)
  // The distance test: touching_avx512 or touching_avx2 when the CPU has them, else the portable
  // loop (the environment variable GRANMIX_PAIR_KERNEL=portable|avx2|avx512 picks one, for tests
  // and benchmarks). Results are the same bit for bit.
  int pair_kernel = kPortable;
  // GRANMIX_EXTRA_REFILTERS=N (a check of the claim that refilters change no result; tests and
  // diagnostics): the plain loop also refilters the list after every step st with (st + 1) % N = 0.
  int extra_refilters = 0;
  double dt = 0, h = 0, Lx = 0, Ly = 0, kn = 0, skin = 0, outer_skin = 0, t0 = 0;
  double U = 0, omega = 0, gsin = 0;
  std::int64_t step = 0;
  int noise = kUniform;
  bool verlet = false;

  // Per particle, in the current cell-sorted order.
  GrainArray<double> x, y, vx, vy, xref, yref, r, m, inv_m, c, b, s;
  // Positions at the last cell rebuild (the outer list's build), unwrapped since; xref, yref are
  // those at the last build or refilter of the list the forces read.
  GrainArray<double> xout, yout;
  // x, y interleaved (2n): the copy touching_avx512 / touching_avx2 read. Kept in step by integrate
  // on every CPU (16 bytes per grain and step; one code path, and a cheap store next to x and y).
  GrainArray<double> xy;
  // This step's contact kicks dt·F/m, x and y interleaved (2n): summed by scatter_kicks<true> and
  // consumed (added to v, then zeroed) by integrate, which also needs the y kick for the wall-hit
  // correction. One 16-byte read-modify-write per grain and contact instead of three scalar ones
  // (vx, vy and a y-kick record): the scatter's chains through memory were 15 % of a step.
  GrainArray<double> kick;
  // A time-skewed row's kicks go to its own buffer, row_kick, whose entry 2(i − row_kick_from)
  // is grain i's (the grains [row_kick_from, …) of the row; −1 outside a row): kick is zero
  // between the rows, so the row needs no other, and the rows do not carry kick's 16 bytes per
  // grain through memory at each block's first row.
  GrainArray<double> row_kick;
  std::int64_t row_kick_from = -1;
  // Where grain i's kicks are, as K[2i] (integrate, add_kicks). The shifted row buffer is formed
  // by integer arithmetic: the pointer itself lies before the buffer; only K[2i] for the row's
  // grains is used.
  double* kicks() {
    if (row_kick_from < 0) return kick.data();
    return reinterpret_cast<double*>(reinterpret_cast<std::uintptr_t>(row_kick.data()) -
                                     static_cast<std::uintptr_t>(row_kick_from) * 2 * sizeof(double));
  }
  GrainArray<std::int32_t> id, sp;
  std::vector<double> beta;  // per species pair: γ_n m_red = beta·√m_red
  // When every grain has its species' mass (the paper; not with mass ∝ D² or a file's own masses)
  // γ_n m_red is a per-pair-of-species constant: no division or square root per contact.
  bool species_masses = false;
  std::vector<double> damping;  // per species pair: beta·√m_red, valid when species_masses
  // Per species pair, valid when species_radii: R_a + R_b and min(R_a, R_b).
  std::vector<double> pair_rsum, pair_rmin;
  // Each species' m, 1/m, c, b, s (valid when species_masses) and radius (when species_radii:
  // every grain has its species' radius, no polydispersity): the rebuild fills the per-grain
  // arrays from these instead of permuting them (5–6 of its 12 permuted arrays). The same
  // values bit for bit: every grain's were computed from the same mass and species.
  bool species_radii = false;
  struct SpeciesConstants {
    double m = 0, inv_m = 0, c = 0, b = 0, s = 0, r = 0;
  };
  std::vector<SpeciesConstants> per_species;

  NeighbourList nl;
  // Positions and velocities to read (the time-skewed blocks' first row reads the block's start
  // from the spare arrays while it writes x, y, vx, vy).
  struct StateView {
    const double* __restrict x;
    const double* __restrict y;
    const double* __restrict vx;
    const double* __restrict vy;
  };
  StateView state() const { return {x.data(), y.data(), vx.data(), vy.data()}; }
  // Where touching pairs go: members, separations r_i − r_j, forces on i; idx, hit: the portable
  // distance test's scratch.
  struct TouchArrays {
    std::int32_t* __restrict i;
    std::int32_t* __restrict j;
    double* __restrict dx;
    double* __restrict dy;
    double* __restrict fx;
    double* __restrict fy;
    std::int32_t* __restrict idx;
    std::uint8_t* __restrict hit;
  };
  struct Touch {
    // The touching pairs in pair order: members i, j as listed, separation (dx, dy) = r_i − r_j
    // (the near periodic image), force (fx, fy) on i; idx: their list indices (the portable
    // distance test only).
    std::vector<std::int32_t> idx, i, j;
    std::vector<double> dx, dy, fx, fy;
    std::vector<std::uint8_t> hit;  // per listed pair of the chunk: 1 when touching (padded to 8)
    std::size_t room = 0;           // pairs every array above holds (each has 8 more lanes)
    std::size_t n = 0;
    std::int32_t worst = -1;  // a particle with δ > R_min, or −1
    // The touching pairs q (in increasing order) with a member outside the particle range
    // [lo, hi) of the thread that computed them. A scatter over a range disjoint from [lo, hi)
    // reads only these (few: the pairs across a range boundary); any other reads every pair.
    std::vector<std::int32_t> foreign;
    std::size_t n_foreign = 0;
    std::int32_t lo = 0, hi = 0;
    void clear() {
      n = n_foreign = 0;
      worst = -1;
    }
    TouchArrays arrays() {
      return {i.data(), j.data(), dx.data(), dy.data(), fx.data(), fy.data(), idx.data(), hit.data()};
    }
  };
  std::vector<Touch> touch;
  // Load balance. The threads' particle ranges are the grains of consecutive runs of cell columns
  // (column_split, T + 1 column boundaries; split, the matching grain boundaries), chosen at each
  // rebuild from each thread's busy time since the last one (see balance). No result depends on
  // the split (the list parts in order are the serial list, the sums run in global pair order),
  // so the threads' speeds, which differ by 1.1–1.5× on the project's VMs and change from run to
  // run, decide only the speed. An empty split means equal shares of the grains.
  std::vector<std::size_t> split;
  std::vector<int> column_split;
  struct alignas(64) Busy {
    std::uint64_t ticks = 0;
  };
  std::vector<Busy> busy;
  std::vector<double> fixed_speed;  // set_thread_speeds: used instead of the measured speeds
  // The list checks. Each thread's integrate reports, for its range, how far the displacements
  // since the last list update (d = x − xref) reach from a centre c, whether a position is not
  // finite, and the bounding box of the displacements since the last cell rebuild (x − xout).
  // - The list still holds every touching pair while all d lie within skin/2 of c, for any c: that
  //   bounds |d_i − d_j| by the skin for every pair. c follows the box's centre (Centre), so a
  //   collective drift (grains carried along by the tray) costs no update.
  // - The outer list still holds every pair within the skin while the box's diagonal is at most
  //   outer_skin − skin (see NeighbourList). The cell rebuild, which re-sorts the grains and so
  //   changes the order of the sums, comes at the first step where it is not (update_due): a
  //   function of the trajectory alone, so every loop (any thread count, time-skewed blocks)
  //   re-sorts at the same steps.
  // - The refilters between, at whatever steps a loop finds them due, change no result: the
  //   touching pairs are the outer list's, in its order, whatever list holds them.
  struct alignas(64) Drift {
    double bad = 0;                         // 1 when a grain's position is not finite
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // cm: bounding box of the displacements since xout
    double reach = 0;                       // cm²: the largest squared distance of a displacement d from c
    // Nothing seen yet: the identity of widen.
    static Drift empty() {
      const double inf = std::numeric_limits<double>::infinity();
      return Drift{0.0, inf, -inf, inf, -inf, 0.0};
    }
    double spread() const {  // cm: the box's diagonal
      const double wx = x1 - x0, wy = y1 - y0;
      return std::sqrt(wx * wx + wy * wy);
    }
    // Takes in another range's flags and box (max, min: the same in any order).
    void widen(const Drift& d) {
      bad = std::max(bad, d.bad);
      x0 = std::min(x0, d.x0);
      x1 = std::max(x1, d.x1);
      y0 = std::min(y0, d.y0);
      y1 = std::max(y1, d.y1);
      reach = std::max(reach, d.reach);
    }
  };
  std::vector<Drift> drift;
  // Threads 0 … T−1's flags and boxes together (max, min: the same for any split).
  static Drift combined(const std::vector<Drift>& per_thread, int T);
  // The centre c of the displacements since the last list update, from the box of those since the
  // last cell rebuild: its centre after the last step plus its change per step, less its centre
  // at the last list update. It only decides when the refilters come.
  struct Centre {
    double box_x = 0, box_y = 0;    // cm: box centre after the last step (0 after a cell rebuild)
    double rate_x = 0, rate_y = 0;  // cm per step: its change over the last step
    double ref_x = 0, ref_y = 0;    // cm: box centre at the last list update
    double x() const { return box_x + rate_x - ref_x; }
    double y() const { return box_y + rate_y - ref_y; }
    // After a step: the box centre of its displacements and its change.
    void follow(const Drift& d) {
      const double bx = 0.5 * (d.x0 + d.x1), by = 0.5 * (d.y0 + d.y1);
      rate_x = bx - box_x;
      rate_y = by - box_y;
      box_x = bx;
      box_y = by;
    }
    // After a list update at the present positions (sorted: a cell rebuild, the box is 0 again).
    void updated(bool sorted) {
      if (sorted) box_x = box_y = 0;
      ref_x = box_x;
      ref_y = box_y;
    }
  };
  Centre centre;  // between advance calls (the step loop's threads hold copies); in checkpoints
  SpinBarrier barrier;
  std::vector<std::int32_t> order;
  // The rebuild's gather targets, swapped with the arrays of the same names; scratch_d: the
  // permutation of the per-grain properties that are not their species' (shared, by range).
  GrainArray<double> x_gathered, y_gathered, vx_gathered, vy_gathered, scratch_d;
  GrainArray<std::int32_t> id_gathered, sp_gathered;
  std::vector<std::int64_t> not_finite;  // per thread: first non-finite grain of its range, or −1
  Timings tm;
  double rebuild_started = 0;  // s (omp_get_wtime), set by thread 0
  std::string error;

  void init(const DemParams& params, const Configuration& cfg);
  // The skins (cm) and the cells for grains of largest diameter dmax. The outer skin is lowered
  // (not below the skin) where the tray would hold fewer than three cells of dmax + outer skin.
  void configure_list(double dmax) {
    skin = resolved_skin(p) * dmax;
    // 0.999: floor(Lx / (dmax + outer skin)) must still give 3 after rounding.
    outer_skin = std::max(skin, std::min(resolved_outer_skin(p) * dmax, 0.999 * Lx / 3 - dmax));
    nl.configure(Lx, Ly, dmax, skin, outer_skin);
    nl.prepare_cells(n);
  }
  // The interleaved positions for NeighbourList::refilter_part's AVX-512 loop when the distance
  // test is the AVX-512 one (GRANMIX_PAIR_KERNEL applies to both), else null.
  const double* refilter_xy() const { return pair_kernel == kAvx512 ? xy.data() : nullptr; }
  // Whether contact_forces_avx512 runs: every grain has its species' radius and mass, and the
  // species-pair tables fit in two registers.
  bool contact_avx512() const {
    return GRANMIX_X86_DISPATCH && pair_kernel == kAvx512 && species_masses && species_radii && ns * ns <= 16;
  }
  void setup_coefficients();
  void ensure_touch_capacity(std::size_t at_least = 0);
  // Thread t's particle range [first, second) out of T: integration, scatter and rebuild share it.
  std::pair<std::size_t, std::size_t> particle_range(int t, int T) const {
    if (split.size() == static_cast<std::size_t>(T) + 1)
      return {split[static_cast<std::size_t>(t)], split[static_cast<std::size_t>(t) + 1]};
    return {n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T),
            n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T)};
  }
  // sort: a cell rebuild (re-sort, both lists; the first build, and when update_due says so), else
  // a refilter of the list from the outer one at the present positions.
  void rebuild(int t = 0, int T = 1, bool sort = true);
  // Wraps x of the grains [a, e) into [0, Lx); false when a position or velocity there is not
  // finite.
  GRANMIX_KERNEL bool wrap_positions(std::size_t a, std::size_t e);
  // xy = (x, y) for the grains [a, e) (integrate keeps it in step after that).
  void interleave_positions(std::size_t a, std::size_t e) {
    for (std::size_t q = a; q < e; ++q) {
      xy[2 * q] = x[q];
      xy[2 * q + 1] = y[q];
    }
  }
  void balance(int T);
  // out.reach: the largest squared distance of a displacement since the last list update from
  // (cx, cy).
  // From: read the grains' state there instead of x, y, vx, vy (Split; the results still go to x,
  // y, vx, vy).
  // Table: every grain has its species' radius and mass and there are at most two species (the
  // paper): R, c, b, s per lane from the species table by a select on the species instead of from
  // the per-grain arrays (the same values bit for bit, see setup_coefficients; 4 loads fewer per
  // grain, and 28 bytes per grain fewer through memory on large trays).
  template <int N, bool Verlet, bool Split, bool Table>
  GRANMIX_KERNEL void integrate(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                Drift& out, const StateView& from);
  template <bool Verlet, bool Split, bool Table>
  void integrate_noise(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView& from) {
    switch (noise) {
      case kUniform:
        return (st & 3) ? integrate<kNoNoise, Verlet, Split, Table>(a, e, st, cx, cy, out, from)
                        : integrate<kUniform, Verlet, Split, Table>(a, e, st, cx, cy, out, from);
      case kGaussian:
        return integrate<kGaussian, Verlet, Split, Table>(a, e, st, cx, cy, out, from);
      default:
        return integrate<kNoNoise, Verlet, Split, Table>(a, e, st, cx, cy, out, from);
    }
  }
  template <bool Verlet, bool Split>
  void integrate_table(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView& from) {
    if (species_masses && species_radii && ns <= 2)
      return integrate_noise<Verlet, Split, true>(a, e, st, cx, cy, out, from);
    return integrate_noise<Verlet, Split, false>(a, e, st, cx, cy, out, from);
  }
  // from: null to update x, y, vx, vy in place.
  // The vector loop's loads and stores on whole cache lines: a range that starts inside one (a
  // time-skewed row, from a cell column's first grain; a second thread's range) integrates its
  // first grains apart (GrainArray starts at a line; each grain's update is independent and the
  // drift's max and min are exact, so the results are the same). At 5·10⁴ grains the plain loop
  // took 2.6 ns per grain and step on aligned arrays and 3.0–3.3 with them one or two doubles off.
  void integrate_dispatch(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                          const StateView* from = nullptr) {
    constexpr std::size_t kLineGrains = 8;  // doubles per 64-byte line
    const std::size_t head = (a + kLineGrains - 1) / kLineGrains * kLineGrains;
    if (head > a && e >= head + 8 * kLineGrains) {
      Drift rest;
      integrate_range(a, head, st, cx, cy, out, from);
      integrate_range(head, e, st, cx, cy, rest, from);
      out.widen(rest);
      return;
    }
    integrate_range(a, e, st, cx, cy, out, from);
  }
  void integrate_range(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView* from) {
    const StateView none{};
    if (from)
      return verlet ? integrate_table<true, true>(a, e, st, cx, cy, out, *from)
                    : integrate_table<false, true>(a, e, st, cx, cy, out, *from);
    return verlet ? integrate_table<true, false>(a, e, st, cx, cy, out, none)
                  : integrate_table<false, false>(a, e, st, cx, cy, out, none);
  }
  double skin_threshold() const { return 0.25 * skin * skin; }
  // After every thread's integrate: which list update the next forces need; updates the centre. A
  // refilter when the list may no longer hold every touching pair (a grain left the skin/2 disc
  // about the centre); a cell rebuild when the outer list may no
  // longer hold every pair within the skin (the outer box's diagonal passed outer_skin − skin, or
  // a value is not finite; with outer_skin = skin, whenever the list needs an update).
  enum ListUpdate { kNoUpdate = 0, kRefilter = 1, kSort = 2 };
  ListUpdate update_due(int T, Centre& c) const;
  ListUpdate update_due(const Drift& all,
                        Centre& c) const;  // the same for the flags and box of every grain
  // Kicks factor·F/m of every thread's buffer onto the grains [a, e): into kick (the step loop,
  // integrate adds them) or straight into the velocities.
  void scatter(std::size_t a, std::size_t e, double factor, int T, bool to_kicks);
  template <bool ToKicks>
  void scatter_kicks(std::size_t a, std::size_t e, double factor, int T);
  // The kicks factor·F/m of the touching pairs [0, nt) onto the grains [lo, hi), in pair order,
  // into kick (as scatter_kicks<true> does for one buffer).
  void add_kicks(const std::int32_t* TI, const std::int32_t* TJ, const double* FX, const double* FY,
                 std::size_t nt, std::int32_t lo, std::int32_t hi, double factor);
  GRANMIX_KERNEL void forces(int t, int T);
  // The touching pairs tb (i, j, dx, dy)[0, nt): their forces into tb (fx, fy). Returns the last q
  // whose overlap ran away (δ > R_min, or coincident centres), else −1.
  template <bool SpeciesMasses, bool Clip>
  GRANMIX_KERNEL std::int32_t contact_forces(const TouchArrays& tb, std::size_t q0, std::size_t nt,
                                             const StateView& in) const;
  // The distance test of the listed pairs [k0, k1) of list and the touching pairs' forces, into out
  // (room for k1 − k0 + 8 pairs; idx and hit: scratch of that size, the portable test's). Returns
  // the count; bad: the index in out of the last runaway pair (δ > R_min, or coincident centres),
  // else −1.
  // no_shifts: every pair's shift is zero (the AVX-512 test then reads none).
  GRANMIX_KERNEL std::size_t touching_forces(const PairList& list, std::size_t k0, std::size_t k1,
                                             const TouchArrays& out, std::int32_t& bad, const StateView& in,
                                             bool no_shifts = false) const;
  void synced(std::vector<double>& svx, std::vector<double>& svy) const;
  template <class F>
  void each_overlap(F&& f) const;

  // Time-skewed blocks (one thread). A step streams every grain's state and the list through memory
  // once per phase; beyond the caches (N ≳ 10⁵) that, not arithmetic, sets the cost (bench/README,
  // "flat scaling"). A block advances up to L steps in one pass over the tray instead: the grains
  // are cut into slabs of G cell columns (a slab's listed pairs reach only itself and the next slab,
  // as the half stencil looks only in +x), and slabs are advanced step after step inside tiles of W
  // slabs that stay in cache: a first trapezoid, then tiles leaning left by a slab per step, then
  // the periodic seam (skew_pass). F(s, t): the distance test and forces of slab s's listed pairs at
  // step t's positions, kept in a scratch area; I(s, t): slab s's kicks summed from F(s − 1, t) and F(s,
  // t) (slab 0: F(0, t), then F(last, t)), which is the global pair order, then its integration. So
  // every grain sees the same operations in the same order as in the plain loop: the results are the
  // same bit for bit (tests/particles/test_skew.cpp), and only the speed depends on the blocks. The
  // list check of each step is known only when all slabs have passed it: each row reduces its
  // box and its displacements' reach from a centre extrapolated from the block's start (any
  // centre bounds the pair distances' change by twice the reach), and at the block's end the steps
  // are checked in order by update_due. So a cell rebuild comes at the plain loop's step (the outer
  // box depends on no centre). A cell rebuild or a refilter due inside the block, a runaway overlap
  // or a non-finite value: the block is undone (its first row wrote into spare arrays, so the start
  // is still there) and run again up to that step, or by the plain loop. Refilters, whose steps
  // change no result (see Drift), come between blocks, before a block the list would not last
  // through, and a block ends at the predicted cell rebuild (skew_plan).
  struct Skew {
    int mode = 0;                             // GRANMIX_SKEW: 0 auto (large trays), 1 on, −1 off
    int columns = 8, width = 32, steps = 64;  // G, W, L (GRANMIX_SKEW_SHAPE="G,W,L"; bench/README)
    bool stale = true;                        // the list changed: slabs and pair ranges again
    // The outer list was checked since the last cell rebuild (outer_checked), and holds what the
    // blocks rely on (outer_fits; see skew_layout): then so does every list filtered from it.
    bool outer_checked = false, outer_fits = false;
    bool usable = false;
    int nslab = 0, ntiles = 0, first_width = 0, backoff = 0;  // first_width: tile 0's, max(W, 2L)
    std::vector<std::int32_t> first;  // nslab + 1: slab s holds the grains [first[s], first[s + 1])
    std::vector<std::size_t> pair0;   // nslab + 1: slab s owns the listed pairs [pair0[s], pair0[s + 1])
    // The first grain of slab s's last cell column: only pairs owned from there on can reach the
    // next slab (owners are in increasing order), so its I reads only that tail of F(s, t).
    std::vector<std::int32_t> edge;
    // The touching pairs: the row's, in a scratch area [0, region) that each row fills again (its I
    // reads F of its own row only), and those later rows read, copied after their row into the
    // carry area [region, region + carry_room) of ti, tj, tfx, tfy (filled in the block's order):
    // each row's last slab's edge pairs (the next tile's or the seam's first I reads them), tile 0's
    // F(t − 1, t) (the seam integrates slab t − 1 at row t) and F(S − 1, 0) (the last tile's row
    // 0). So a tile's rows keep ≈ 20 kB of pairs in cache, not all of its L rows' (with an arena per
    // tile of L rows, two of them alternating, ≈ 1.2 MB at L = 32, more than a Zen 5 core's 1 MB L2).
    std::size_t region = 0, carry_room = 0;
    std::vector<std::int32_t> ti, tj, idx;
    std::vector<double> tdx, tdy, tfx, tfy;
    std::vector<std::uint8_t> hit;
    std::size_t cursor = 0, carried = 0;  // pairs in the scratch area and in the carry area
    // F(s, t) was computed by one skew_forces call for the slabs [s0, s1) at row t (a run): its
    // touching pairs, owners in increasing order, are [off, off + cnt) of the scratch or the carry area. A
    // slab's own pairs within the run are found when needed (skew_slab): I needs them for at most four slabs
    // per row (its range's first slab when the run starts a slab earlier, the edge slabs), where a
    // scan of every slab's boundaries in each row mispredicted ≈ 2 branches per slab (at 5·10⁵
    // grains, 1500 steps of blocks took 2.20–2.33 s with it, 2.15 s without). Slab-major (s·L + t):
    // a tile's accesses stay on few pages (row-major, at N = 2·10⁶ each row was 200 kB away: TLB
    // misses, +1 tick per grain).
    struct Part {
      std::size_t off = 0;
      std::uint32_t cnt = 0;
      std::int32_t s0 = 0, s1 = 0;
    };
    std::vector<Part> part;
    GrainArray<double> sx, sy, svx, svy;   // spare x, y, vx, vy: the block's start during a block
    std::size_t saved = 0;                 // grains [0, saved) have moved in this block
    std::vector<Drift> row;                // per step: flags, box, reach about (pcx, pcy)
    std::vector<double> pcx, pcy;          // per step: the extrapolated centre
    bool failed = false;
    std::int64_t blocks = 0, undone = 0;
    // Steps between list updates (a running mean) and the step of the last one: before the reach's
    // rate is known, blocks are a tenth of the interval (at most L).
    double interval = 1e9;
    std::int64_t last_update = -1;
    double touch_share = 0.25;  // touching pairs per listed pair the areas are sized for
    bool arena_full = false;
    // The list needs an update at the first step whose displacements reach farther than skin/2
    // from the centre (Drift::reach). Their reach grows steadily, ≈ 1 % of skin/2 per step in the
    // bench workload, so the update can be made before the block in which it would fall; the
    // spread (the outer box's diagonal, Drift::spread) too, and the block ends at the cell
    // rebuild (see skew_plan).
    double reach_now = 0;    // cm: the reach after the last step (0 after a list update)
    double reach_rate = 0;   // cm per step, from the last block of ≥ 8 steps (0: not known)
    double spread_now = 0;   // cm: the spread after the last step (0 after a cell rebuild)
    double spread_rate = 0;  // cm per step, as reach_rate
  };
  Skew skew;
  bool touch_stale = false;  // touch holds forces of an earlier step (after time-skewed blocks)
  // touch is what forces() gives now: false after init (the velocities moved by −(dt/2)F/m after
  // the forces) and after a checkpoint load (its table may be such an initial one). A block's
  // first row computes those forces again, so it waits for one plain step.
  bool touch_recomputable = false;
  void read_environment();  // GRANMIX_SKEW, GRANMIX_SKEW_SHAPE, GRANMIX_EXTRA_REFILTERS (init)
  // The next block: its length (< 2: a plain step) and whether the list is refiltered before it.
  // The reach's rate is taken kFaster times larger (the reach, a maximum over the grains, grows by
  // jumps). A block lasts while the reach stays within kEarly·skin/2, up to L steps; where the
  // list would not last the block, it is refiltered first and the block reckoned from a reach of
  // 0 (a refilter costs about one more pass over memory, as a block does, and where it comes
  // changes no result; a block that ended the list's life was undone by a jump of the reach in ≈ 1
  // of 20 at L = 64). A cell rebuild must come at its own step, and the block ends at the
  // predicted one: the spread, set by the grains at the box's edges, grows almost linearly (its
  // steps differed from the rate by < 1 % on the 2·10⁶-grain bench tray), so its rate is taken
  // only kSpreadFaster times larger; a prediction one step early costs a plain step, one late
  // the block. An update inside a block costs the whole block again. Without a rate: a tenth of
  // the interval between list updates.
  static constexpr double kEarly = 0.99, kFaster = 1.2, kSpreadFaster = 1.05;
  struct SkewPlan {
    int len = 0;
    bool refilter = false;
  };
  SkewPlan skew_plan() const {
    const Skew& k = skew;
    const double L = static_cast<double>(k.steps), half = 0.5 * skin, room = outer_skin - skin;
    double list_now = std::max(2.0, k.interval / 10.0), list_fresh = list_now;  // steps the list lasts
    if (k.reach_rate > 0) {
      const double rate = kFaster * k.reach_rate;
      list_now = std::floor((kEarly * half - k.reach_now) / rate);
      list_fresh = std::floor(kEarly * half / rate);
    }
    double len = L;
    if (k.spread_rate > 0) {  // the block ends at the predicted re-sort
      const double at = std::floor((room - k.spread_now) / (kSpreadFaster * k.spread_rate)) + 1.0;
      len = std::min(len, std::max(1.0, at));
    }
    if (list_now >= len) return {static_cast<int>(std::max(1.0, len)), false};
    if (k.reach_rate > 0 && k.reach_now > 0 && list_fresh > list_now)
      return {static_cast<int>(std::clamp(std::min(len, list_fresh), 1.0, L)), true};
    return {static_cast<int>(std::clamp(list_now, 2.0, L)), false};
  }
  // The growth per step of the reach (Spread: the spread) over the second half of the last
  // block's rows (len ≥ 8).
  template <bool Spread>
  double row_slope(int len) const {
    const auto at = [&](int t) {
      const Drift& d = skew.row[static_cast<std::size_t>(t)];
      return Spread ? d.spread() : std::sqrt(d.reach);
    };
    const int a = len / 2;
    return (at(len - 1) - at(a)) / (len - 1 - a);
  }
  bool skew_wanted() const;  // for one thread
  bool skew_instead_of_two() const;  // one thread in blocks instead of a team of two
  void skew_layout();
  struct SkewResult {
    int steps = 0;         // steps advanced (0: none, run the plain loop)
    ListUpdate update = kNoUpdate;  // the list update due now (the block's last step asked)
    int plain = 0;         // with steps = 0: plain steps to run before the next block
  };
  SkewResult skew_block(std::int64_t st, int len, Centre& centre);
  // After a block of len steps: the reach and spread after it, and their rates (len ≥ 8).
  void skew_rates(int len) {
    Skew& k = skew;
    const Drift& last = k.row[static_cast<std::size_t>(len) - 1];
    k.reach_now = std::sqrt(last.reach);
    k.spread_now = last.spread();
    if (len >= 8) {
      k.reach_rate = row_slope<false>(len);
      k.spread_rate = row_slope<true>(len);
    }
  }
  void skew_pass(std::int64_t st, int len);
  // F(s, t) and I(s, t) for the slabs [s0, s1) (see Skew).
  void skew_forces(int s0, int s1, int t);
  // Slab sl's F(sl, t) (edge_only: its edge pairs) from the scratch area into the carry area.
  void skew_carry(int sl, int t, bool edge_only);
  void skew_integrate(int s0, int s1, int t, std::int64_t st);
  void skew_undo();
  // Slab sl's touching pairs of F(sl, t) in the scratch or carry area, [begin, end); edge_only: those owned
  // from its last cell column on.
  struct SlabPairs {
    std::size_t begin, end;
  };
  SlabPairs skew_slab(int sl, int t, bool edge_only) const;
  void skew_swap();  // x, y, vx, vy and the spare arrays change places
  // touch again at the present positions (after skewed blocks); false on a runaway overlap.
  bool refresh_touch();
  double time_at(std::int64_t st) const { return t0 + static_cast<double>(st) * dt; }
  std::string describe(std::int32_t k, const std::string& what) const;
};

std::string Simulation::Impl::describe(std::int32_t k, const std::string& what) const {
  std::ostringstream os;
  os.precision(6);
  os << "step " << step << " (t = " << time_at(step) << " s): particle " << (k >= 0 ? id[k] : -1)
     << " (species " << (k >= 0 ? names[sp[k]] : "?") << "): " << what
     << "; likely cause: dt = " << dt << " s too large for the contact time t_c,min = "
     << min_contact_time(p) << " s, or kn = " << kn << " g/s² too stiff for the impact speeds";
  return os.str();
}

void Simulation::Impl::init(const DemParams& params, const Configuration& cfg) {
  p = params;
  for (const auto& s0 : p.species) names.push_back(s0.name);
  ns = static_cast<int>(names.size());
  if (ns == 0) throw std::invalid_argument("DEM: at least one species is needed");
  n = cfg.size();
  if (n == 0) throw std::invalid_argument("DEM: the initial state has no grains");
  dt = resolved_dt(p);
  const double tc = min_contact_time(p);
  if (!(dt > 0) || dt > tc / 10)
    throw std::invalid_argument("DEM: dt = " + std::to_string(dt) + " s is above t_c,min/10 = " +
                                std::to_string(tc / 10) + " s (stiffest pair); use a smaller dt or dt = \"auto\"");
  h = 0.5 * dt;
  Lx = p.tray.Lx;
  Ly = p.tray.Ly;
  kn = p.contact.kn;
  t0 = cfg.time;
  U = p.tray.peak_speed();
  omega = p.tray.omega();
  gsin = p.tray.g * std::sin(p.tray.theta_deg * M_PI / 180.0);
  noise = p.noise_gamma <= 0 ? kNoNoise : (p.noise == "gaussian" ? kGaussian : kUniform);
  if (p.noise != "uniform" && p.noise != "gaussian")
    throw std::invalid_argument("DEM: noise must be uniform or gaussian");
  if (p.integrator != "ou_split" && p.integrator != "verlet")
    throw std::invalid_argument("DEM: integrator must be ou_split or verlet");
  verlet = p.integrator == "verlet";
  nthreads = resolved_threads(p);
  active_threads = nthreads;
  pair_kernel = choose_pair_kernel();
  read_environment();

  beta.assign(ns * ns, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int c2 = 0; c2 < ns; ++c2) {
      const double e = restitution(p, a, c2);
      const double le = std::log(e);
      beta[a * ns + c2] = 2.0 * std::sqrt(kn) * std::abs(le) / std::sqrt(M_PI * M_PI + le * le);
    }

  x.resize(n); y.resize(n); vx.resize(n); vy.resize(n); r.resize(n); m.resize(n);
  id.resize(n); sp.resize(n);
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& nm = cfg.species_names.at(cfg.species[i]);
    int s0 = -1;
    for (int q = 0; q < ns; ++q)
      if (names[q] == nm) s0 = q;
    if (s0 < 0) throw std::invalid_argument("DEM: initial state has unknown species '" + nm + "'");
    sp[i] = s0;
    id[i] = static_cast<std::int32_t>(i);
    x[i] = cfg.x[i];
    y[i] = cfg.y[i];
    vx[i] = cfg.vx[i];
    vy[i] = cfg.vy[i];
    r[i] = cfg.radius[i];
    const auto& spp = p.species[s0];
    const double rel = 2 * r[i] / spp.diameter;
    m[i] = !cfg.mass.empty() && cfg.mass[i] > 0
               ? cfg.mass[i]
               : (p.mass_scales_with_area ? spp.mass * rel * rel : spp.mass);
    if (!(r[i] > 0) || 2 * r[i] > Ly) throw std::invalid_argument("DEM: grain radius out of range");
    if (!(y[i] >= r[i] - 1e-9 * Ly && y[i] <= Ly - r[i] + 1e-9 * Ly))
      throw std::invalid_argument("DEM: grain " + std::to_string(i) + " lies outside the walls");
    y[i] = std::min(std::max(y[i], r[i]), Ly - r[i]);
    dmax = std::max(dmax, 2 * r[i]);
  }
  configure_list(dmax);
  setup_coefficients();
  kick.assign(2 * n, 0.0);
  drift.assign(static_cast<std::size_t>(nthreads), Drift{});
  touch.resize(nthreads);
  not_finite.assign(static_cast<std::size_t>(nthreads), -1);
  busy.assign(static_cast<std::size_t>(nthreads), Busy{});
  nl.pairs.reserve(4 * n);
  rebuild();
  if (!error.empty()) throw NumericalError(error);
  // Initial forces with v(0); stored velocity is v − (dt/2) F/m so the first kick gives v + (dt/2) F/m.
  for (int t = 0; t < nthreads; ++t) forces(t, nthreads);
  scatter(0, n, -h, nthreads, false);
}

void Simulation::Impl::setup_coefficients() {
  inv_m.resize(n); c.resize(n); b.resize(n); s.resize(n);
  std::vector<double> species_mass(ns, -1.0);
  species_masses = true;
  for (std::size_t i = 0; i < n; ++i) {
    double& ms = species_mass[sp[i]];
    if (ms < 0) ms = m[i];
    if (m[i] != ms) species_masses = false;
  }
  // Padded to 16 entries: contact_forces_avx512 loads each table as two registers.
  const std::size_t tables = std::max<std::size_t>(16, static_cast<std::size_t>(ns) * ns);
  damping.assign(tables, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int q = 0; q < ns; ++q) {  // the contact loop's own expression, so results are bit-identical
      const double ma = species_mass[a], mq = species_mass[q];
      damping[a * ns + q] = ma > 0 && mq > 0 ? beta[a * ns + q] * std::sqrt(ma * mq / (ma + mq)) : 0.0;
    }
  const double G = p.noise_gamma;
  // Uniform kicks come every fourth step (see integrate) and carry the variance of four steps:
  // Σ_{k<4} c^{2k} var, exact for the OU sub-step (= G/(μm)(1 − c⁸)) and for 4 explicit steps.
  const int kick_every = noise == kUniform ? 4 : 1;
  const double kick = noise == kUniform ? std::sqrt(12.0) : 1.0;  // centred uniform: variance 1/12
  for (std::size_t i = 0; i < n; ++i) {
    const double mu = p.species[sp[i]].mu, mi = m[i];
    inv_m[i] = 1.0 / mi;
    double var;
    if (verlet) {  // explicit: v += dt(−(v − v_tray) μ/m + g sinθ) + √(2Γdt)/m ξ
      c[i] = 1.0 - dt * mu / mi;
      b[i] = gsin * dt;
      var = 2 * G * dt / (mi * mi);
    } else if (mu > 0) {  // exact OU over dt with τ = m/μ
      const double tau = mi / mu;
      c[i] = std::exp(-dt / tau);
      b[i] = gsin * tau * (1.0 - c[i]);
      var = G / (mu * mi) * (1.0 - c[i] * c[i]);
    } else {  // no drag: free acceleration and velocity diffusion D_v = Γ/m²
      c[i] = 1.0;
      b[i] = gsin * dt;
      var = 2 * G * dt / (mi * mi);
    }
    double sum = 0, ck = 1;
    for (int k = 0; k < kick_every; ++k, ck *= c[i] * c[i]) sum += ck;
    s[i] = std::sqrt(var * sum) * kick;
  }
  per_species.assign(static_cast<std::size_t>(ns), SpeciesConstants{});
  std::vector<bool> seen(static_cast<std::size_t>(ns), false);
  species_radii = true;
  for (std::size_t i = 0; i < n; ++i) {
    SpeciesConstants& k = per_species[static_cast<std::size_t>(sp[i])];
    if (!seen[static_cast<std::size_t>(sp[i])]) {
      seen[static_cast<std::size_t>(sp[i])] = true;
      k = SpeciesConstants{m[i], inv_m[i], c[i], b[i], s[i], r[i]};
    }
    species_radii = species_radii && r[i] == k.r;
  }
  pair_rsum.assign(tables, 0.0);
  pair_rmin.assign(tables, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int q = 0; q < ns; ++q) {  // R[i] + R[j] and std::min(R[i], R[j]) of the contact loop
      const double ra = per_species[static_cast<std::size_t>(a)].r,
                   rq = per_species[static_cast<std::size_t>(q)].r;
      pair_rsum[a * ns + q] = ra + rq;
      pair_rmin[a * ns + q] = std::min(ra, rq);
    }
}

void Simulation::Impl::ensure_touch_capacity(std::size_t at_least) {
  // A thread tests either its own part of the list or an equal share of the whole list.
  const std::size_t share = nl.parts() == active_threads ? nl.largest_part() : nl.size() / active_threads;
  const std::size_t chunk = std::max(share + 2, at_least);
  for (auto& t : touch)
    if (t.room < chunk) {
      t.room = chunk + chunk / 4;
      // + 8: touching_avx512 stores eight lanes at a time, list_flagged reads 8 flags past the end
      const std::size_t len = t.room + 8;
      for (auto* v : {&t.idx, &t.i, &t.j, &t.foreign}) v->resize(len);
      for (auto* v : {&t.dx, &t.dy, &t.fx, &t.fy}) v->resize(len);
      t.hit.assign(len, 0);
    }
}

bool Simulation::Impl::wrap_positions(std::size_t a, std::size_t e) {
  double* __restrict X = x.data();
  const double* __restrict Y = y.data();
  const double* __restrict VX = vx.data();
  const double* __restrict VY = vy.data();
  const double lx = Lx;
  double finite = 0;  // 0 · v is 0 for finite v, NaN otherwise
#pragma omp simd reduction(+ : finite)
  for (std::size_t i = a; i < e; ++i) {
    finite += 0.0 * X[i] + 0.0 * Y[i] + 0.0 * VX[i] + 0.0 * VY[i];
    double xi = X[i] - lx * std::floor(X[i] / lx);
    xi = xi >= lx ? xi - lx : xi;
    X[i] = xi;
  }
  return finite == 0;
}

// Thread t of T (all T call it; T = 1 outside the step loop's region). Each thread checks and
// wraps its own particle range and assigns its grains' cells, one thread counting-sorts by cell,
// the threads gather the grains of their own destination range into the new order and build the
// pair list for their own cell columns; each keeps its part (forces tests it in place). The parts
// in order and the new order are those of a serial rebuild for any T. Working by range keeps each
// thread's share of the arrays and of the list in its own cache; thread 0 merging the parts made
// thread 1's next pair search 3× slower (measured, sheared state at dt = "auto", 2 threads).
void Simulation::Impl::rebuild(int t, int T, bool sort) {
  // A barrier whose last thread runs f (with one thread, just f).
  const auto sync_then = [&](auto&& f) {
    if (T > 1)
      barrier.wait(f);
    else
      f();
  };
  const auto sync = [&] { sync_then([] {}); };
  if (t == 0) {
    rebuild_started = omp_get_wtime();
    skew.stale = true;
    if (skew.last_update >= 0) {  // (not the first build)
      const double since = static_cast<double>(step - skew.last_update);
      skew.interval = skew.interval > 1e8 ? since : 0.75 * skew.interval + 0.25 * since;
    }
    skew.last_update = step;
    skew.reach_now = 0;
    if (sort) skew.spread_now = 0;
    if (sort) skew.outer_checked = false;
  }
  if (!sort) {
    // The list from the outer one at the present positions, which become the skin check's reference.
    const std::uint64_t work0 = busy_clock(T);
    const double* XY = refilter_xy();
    if (nl.parts() == T)
      nl.refilter_part(t, x.data(), y.data(), XY);
    else if (t == 0)  // a whole list (built by another team size, or loaded): one thread
      nl.refilter_part(0, x.data(), y.data(), XY);
    const auto range = particle_range(t, T);
    std::copy(x.begin() + static_cast<std::ptrdiff_t>(range.first),
              x.begin() + static_cast<std::ptrdiff_t>(range.second),
              xref.begin() + static_cast<std::ptrdiff_t>(range.first));
    std::copy(y.begin() + static_cast<std::ptrdiff_t>(range.first),
              y.begin() + static_cast<std::ptrdiff_t>(range.second),
              yref.begin() + static_cast<std::ptrdiff_t>(range.first));
    busy[static_cast<std::size_t>(t)].ticks += busy_clock(T) - work0;
    sync_then([&] {
      ensure_touch_capacity();
      ++tm.refilters;
      tm.neighbour_s += omp_get_wtime() - rebuild_started;
    });
    return;
  }
  // Wrap x into [0, Lx) and find each grain's cell, for this thread's old range, in one loop the
  // compiler vectorises (a scalar one, stopping at the first non-finite grain, took 13 μs of a
  // 126 μs rebuild on one thread); the first non-finite grain is looked up only when there is one.
  const auto old_range = particle_range(t, T);
  {
    std::int64_t bad = -1;
    if (wrap_positions(old_range.first, old_range.second)) {
      nl.assign_cells(x.data(), y.data(), old_range.first, old_range.second);
    } else {
      for (std::size_t i = old_range.first; i < old_range.second && bad < 0; ++i)
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(vx[i]) || !std::isfinite(vy[i]))
          bad = static_cast<std::int64_t>(i);
    }
    not_finite[static_cast<std::size_t>(t)] = bad;
  }
  // The serial part, by the last thread to arrive while the others wait.
  const auto sort_and_split = [&] {
    for (int u = 0; u < T && error.empty(); ++u)  // the first such grain in particle order
      if (not_finite[static_cast<std::size_t>(u)] >= 0)
        error = describe(static_cast<std::int32_t>(not_finite[static_cast<std::size_t>(u)]),
                         "position or velocity is not finite");
    if (error.empty()) {
      nl.cell_order_assigned(n, order);
      balance(T);
      nl.prepare_sorted(T);
      if (!species_radii || !species_masses) scratch_d.resize(n);
      for (auto* v : {&xref, &yref, &xout, &yout, &x_gathered, &y_gathered, &vx_gathered, &vy_gathered})
        v->resize(n);
      for (auto* v : {&id_gathered, &sp_gathered}) v->resize(n);
      xy.resize(2 * n);
    }
  };
  sync_then(sort_and_split);
  if (!error.empty()) return;
  const std::uint64_t work0 = busy_clock(T);
  const auto range = particle_range(t, T);  // the new split
  const std::size_t a = range.first, e = range.second;  // (plain names: the permute lambda uses them)
  const std::int32_t* const ord = order.data();
  // The state and identity of the grains of this range, gathered into the spare arrays (and the
  // reference positions of the skin check), which the last thread to arrive then swaps in: one
  // barrier and no copy back (one barrier per array and a copy back took 24 μs of a 2-thread
  // rebuild of the sheared Fig. 1a state, as long as on one thread).
  {
    const double* __restrict X = x.data();
    const double* __restrict Y = y.data();
    const double* __restrict VX = vx.data();
    const double* __restrict VY = vy.data();
    const std::int32_t* __restrict ID = id.data();
    const std::int32_t* __restrict SP = sp.data();
    double* __restrict XG = x_gathered.data();
    double* __restrict YG = y_gathered.data();
    double* __restrict XR = xref.data();
    double* __restrict YR = yref.data();
    double* __restrict XO = xout.data();
    double* __restrict YO = yout.data();
    double* __restrict VXG = vx_gathered.data();
    double* __restrict VYG = vy_gathered.data();
    std::int32_t* __restrict IDG = id_gathered.data();
    std::int32_t* __restrict SPG = sp_gathered.data();
    for (std::size_t q = a; q < e; ++q) {
      const std::int32_t o = ord[q];
      XG[q] = XR[q] = XO[q] = X[o];
      YG[q] = YR[q] = YO[q] = Y[o];
      VXG[q] = VX[o];
      VYG[q] = VY[o];
      IDG[q] = ID[o];
      SPG[q] = SP[o];
    }
  }
  // Grain by grain properties that are not their species' (polydispersity, masses ∝ D² or from a
  // file): array by array through the shared scratch (gather this range, wait until every thread
  // has read the array, copy the range back; the next array's gather writes only this range).
  const auto permute = [&](GrainArray<double>& v) {
    for (std::size_t q = a; q < e; ++q) scratch_d[q] = v[ord[q]];
    sync();
    for (std::size_t q = a; q < e; ++q) v[q] = scratch_d[q];
  };
  if (!species_radii) permute(r);
  if (!species_masses)
    for (GrainArray<double>* v : {&m, &inv_m, &c, &b, &s}) permute(*v);
  const auto swap_in = [&] {
    x.swap(x_gathered);
    y.swap(y_gathered);
    vx.swap(vx_gathered);
    vy.swap(vy_gathered);
    id.swap(id_gathered);
    sp.swap(sp_gathered);
  };
  sync_then(swap_in);
  if (species_radii)
    for (std::size_t q = a; q < e; ++q) r[q] = per_species[static_cast<std::size_t>(sp[q])].r;
  if (species_masses) {
    for (std::size_t q = a; q < e; ++q) {
      const SpeciesConstants& k = per_species[static_cast<std::size_t>(sp[q])];
      m[q] = k.m;
      inv_m[q] = k.inv_m;
      c[q] = k.c;
      b[q] = k.b;
      s[q] = k.s;
    }
  }
  interleave_positions(a, e);
  sync();
  nl.build_part(t, column_split[static_cast<std::size_t>(t)], column_split[static_cast<std::size_t>(t) + 1],
                x.data(), y.data(), r.data(), refilter_xy());  // x, y (and xy) were just put in cell order
  busy[static_cast<std::size_t>(t)].ticks += busy_clock(T) - work0;
  // Each thread keeps its part: merging meant pulling part t into thread 0's cache.
  const auto finish = [&] {
    ensure_touch_capacity();
    ++tm.rebuilds;
    tm.neighbour_s += omp_get_wtime() - rebuild_started;
  };
  sync_then(finish);
}

// Thread 0, after cell_order: the new split. Thread u's speed is the grains it handled per tick of
// busy time (scatter, integration, its share of the rebuild and the forces, barrier waits left
// out); the new shares are proportional to the speeds, moved halfway from the old shares (a
// measurement spoiled by a preempted thread shifts the split by half at most) and kept within
// [1/2, 3/2] of equal. Boundaries fall between cell columns, ≈ Ly/D grains apart.
void Simulation::Impl::balance(int T) {
  const std::size_t Tz = static_cast<std::size_t>(T);
  std::vector<double> share(Tz, 1.0 / T);
  if (split.size() == Tz + 1) {
    const bool fixed = fixed_speed.size() >= Tz;
    std::vector<double> speed(Tz);
    double total = 0;
    bool measured = true;  // every thread had grains and time (else: equal shares)
    for (std::size_t u = 0; u < Tz; ++u) {
      const double grains = static_cast<double>(split[u + 1] - split[u]);
      const double spent = static_cast<double>(busy[u].ticks);
      measured = measured && (fixed || (grains > 0 && spent > 0));
      speed[u] = fixed ? fixed_speed[u] : spent > 0 ? grains / spent : 0.0;
      total += speed[u];
    }
    if (measured && total > 0) {
      double sum = 0;
      for (std::size_t u = 0; u < Tz; ++u) {
        const double old_share = static_cast<double>(split[u + 1] - split[u]) / static_cast<double>(n);
        share[u] = std::clamp(0.5 * old_share + 0.5 * speed[u] / total, 0.5 / T, 1.5 / T);
        sum += share[u];
      }
      for (double& w : share) w /= sum;
    }
  }
  for (auto& bz : busy) bz.ticks = 0;
  const int nx = nl.columns();
  column_split.assign(Tz + 1, 0);
  column_split[Tz] = nx;
  double cumulative = 0;
  for (std::size_t u = 1; u < Tz; ++u) {
    cumulative += share[u - 1];
    const double target = cumulative * static_cast<double>(n);
    int cx = column_split[u - 1];
    while (cx < nx && nl.first_in_column(cx) < target) ++cx;
    if (cx > column_split[u - 1] && target - nl.first_in_column(cx - 1) < nl.first_in_column(cx) - target) --cx;
    column_split[u] = cx;
  }
  split.assign(Tz + 1, 0);
  for (std::size_t u = 0; u <= Tz; ++u) split[u] = static_cast<std::size_t>(nl.first_in_column(column_split[u]));
}

// Uniform kicks (the default): one Philox2x32-10 call per grain every fourth step (counter =
// (grain id, step/4), key = hash(seed, step/4 high bits)) gives two 32-bit words, one centred
// uniform per component, and that kick carries the variance of the four steps (setup_coefficients);
// the other three steps integrate without noise. This is the same SDE with the noise resolved at
// 4 dt = 24 μs instead of dt: over one drag time τ (≥ 3600 kicks for the paper's light grains,
// 1.5·10⁵ for the heavy ones) the kicks sum to a Gaussian of the OU variance, and within the four
// steps the variance deviates from G/(μm) by at most 1 − c⁶ ≈ 6 dt/τ (4·10⁻⁴ for the light grains).
// Quality: Philox2x32-10 passes TestU01 BigCrush (Salmon et al. 2011); distinct (id, step/4)
// counters give independent outputs. Tested by the equipartition (3 %) and kurtosis checks of
// tests/particles/test_tray.cpp; noise = "gaussian" draws exact normals every step.
template <int N, bool Verlet, bool Split, bool Table>
void Simulation::Impl::integrate(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                 Drift& out, const StateView& from) {
  // Drive at the centre of the OU sub-step (ou_split) or at t_n (leapfrog).
  const double vt = U * std::sin(omega * (time_at(st) + (Verlet ? 0.0 : h)));
  const std::uint64_t ctr = N == kUniform ? static_cast<std::uint64_t>(st) >> 2 : static_cast<std::uint64_t>(st);
  const std::uint32_t key = Philox2x32::step_key(p.seed, ctr);
  const std::uint32_t c1 = static_cast<std::uint32_t>(ctr);
  const double hs = Verlet ? dt : h;
  const double ly = Ly;
  double* __restrict X = x.data();
  double* __restrict Y = y.data();
  double* __restrict VX = vx.data();
  double* __restrict VY = vy.data();
  // Split: the old state from `from` (other arrays), else from X, Y, VX, VY themselves.
  const double* __restrict XI = from.x;
  const double* __restrict YI = from.y;
  const double* __restrict VXI = from.vx;
  const double* __restrict VYI = from.vy;
  const double* __restrict XR = xref.data();
  const double* __restrict YR = yref.data();
  const double* __restrict XO = xout.data();
  const double* __restrict YO = yout.data();
  const double* __restrict R = r.data();
  const double* __restrict C = c.data();
  const double* __restrict B = b.data();
  const double* __restrict S = s.data();
  const std::int32_t* __restrict SP = sp.data();
  const SpeciesConstants k0 = Table ? per_species[0] : SpeciesConstants{};
  const SpeciesConstants k1 = Table ? per_species[ns > 1 ? 1 : 0] : SpeciesConstants{};
  const std::int32_t* __restrict ID = id.data();
  double* __restrict K = kicks();
  double* __restrict XY = xy.data();
  // Max and min reductions vectorise (see Drift).
  double bad = 0, reach = 0;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  // Uniform kicks: the Philox words of a block first, by the hand-vectorised philox_block. Inside
  // the update loop the ten dependent multiply rounds left the loop latency-bound (measured: 8.6 ns
  // per grain for ~28 instructions); GCC's own vectorisation of a separate loop still took 5.5 ns.
  constexpr std::size_t kBlock = N == kUniform ? 512 : static_cast<std::size_t>(-1);
  alignas(64) std::uint32_t W0[N == kUniform ? kBlock : 1], W1[N == kUniform ? kBlock : 1];
  for (std::size_t b0 = a, b1 = a; b0 < e; b0 = b1) {
    b1 = b0 + std::min(kBlock, e - b0);
    if constexpr (N == kUniform) philox_block(ID + b0, b1 - b0, c1, key, W0, W1);
#pragma omp simd reduction(max : bad, x1, y1, reach) reduction(min : x0, y0)
    for (std::size_t i = b0; i < b1; ++i) {
      double n0 = 0, n1 = 0;
      if constexpr (N == kUniform) {
        n0 = centred_uniform(W0[i - b0]);
        n1 = centred_uniform(W1[i - b0]);
      } else if constexpr (N == kGaussian) {
        std::uint32_t o0, o1;
        Philox2x32::generate(static_cast<std::uint32_t>(ID[i]), c1, key, o0, o1);
        const double rad = std::sqrt(-2.0 * std::log(open_uniform(o0)));
        const double ang = 2.0 * M_PI * (static_cast<double>(o1) * (1.0 / 4294967296.0));
        n0 = rad * std::cos(ang);
        n1 = rad * std::sin(ang);
      }
      const double kx = K[2 * i], ky = K[2 * i + 1];  // this step's contact kicks
      K[2 * i] = 0.0;
      K[2 * i + 1] = 0.0;
      const double x_old = Split ? XI[i] : X[i], y_old = Split ? YI[i] : Y[i];
      const bool second = Table && SP[i] != 0;
      const double ci = Table ? (second ? k1.c : k0.c) : C[i], bi = Table ? (second ? k1.b : k0.b) : B[i];
      const double si = Table ? (second ? k1.s : k0.s) : S[i], ri = Table ? (second ? k1.r : k0.r) : R[i];
      const double vxo = (Split ? VXI[i] : VX[i]) + kx, vyo = (Split ? VYI[i] : VY[i]) + ky;
      const double vxn = vxo * ci + (1.0 - ci) * vt + bi + si * n0;
      double vyn = vyo * ci + si * n1;
      // ou_split: half drift with the old velocity, OU step, half drift with the new one, as
      // x + (dt/2)(v_old + v_new); leapfrog: x + dt v_new.
      const double xn = Verlet ? x_old + hs * vxn : x_old + hs * (vxo + vxn);
      double yn = Verlet ? y_old + hs * vyn : y_old + hs * (vyo + vyn);
      // Elastic hard walls by reflection: mirror the position, point v_y away from the wall.
      // A grain reflected while a contact force acts on it (y kick k = ky = dt F_y/m this step): the
      // flip happens at the fraction f of the step along the straight path y0 → yn, and the exact
      // motion under a constant force adds k(1 − 2f) to the flipped velocity. Without it a grain
      // pressed on the wall gains or loses O(v F dt) energy per hit. Computed for every lane and
      // selected, so the loop stays branch-free.
      // A crossing grain starts inside (lo ≤ y0 ≤ hi, kept by the previous reflection), so
      // f = (y0 − wall)/(y0 − yn) lies in [0, 1) without abs or clamps; in the other lanes it may be
      // anything (even 0/0) and is discarded by the selects. (One reflection per step: a grain that
      // crossed the whole gap Ly − 2R within one step, possible only for grains almost as wide as
      // the tray, would need a second one; not handled.)
      const double lo = ri, hi = ly - ri;
      const double ay = std::fabs(vyn);
      const bool below = yn < lo;
      const bool crossed = below | (yn > hi);
      const double wall = below ? lo : hi;
      const double f = (y_old - wall) / (y_old - yn);
      const double corr = ky * (1.0 - 2.0 * f);
      vyn = crossed ? (below ? ay : -ay) + corr : vyn;
      yn = crossed ? 2.0 * wall - yn : yn;
      X[i] = xn;
      Y[i] = yn;
      XY[2 * i] = xn;
      XY[2 * i + 1] = yn;
      VX[i] = vxn;
      VY[i] = vyn;
      const double ex = xn - XR[i], ey = yn - YR[i];
      const double fx = ex - cx, fy = ey - cy;
      reach = std::max(reach, fx * fx + fy * fy);
      bad = std::max(bad, ex == ex && ey == ey ? 0.0 : 1.0);     // the box would skip a NaN
      const double gx = xn - XO[i], gy = yn - YO[i];
      x0 = std::min(x0, gx);
      x1 = std::max(x1, gx);
      y0 = std::min(y0, gy);
      y1 = std::max(y1, gy);
    }
  }
  // (A NaN may drop out of the max: bad has it, and it re-sorts, which reports it.)
  out = Drift{bad, x0, x1, y0, y1, reach};
}

Simulation::Impl::Drift Simulation::Impl::combined(const std::vector<Drift>& per_thread, int T) {
  Drift all = per_thread[0];
  for (int u = 1; u < T; ++u) all.widen(per_thread[static_cast<std::size_t>(u)]);
  return all;
}

Simulation::Impl::ListUpdate Simulation::Impl::update_due(int T, Centre& c) const {
  return update_due(combined(drift, T), c);
}

Simulation::Impl::ListUpdate Simulation::Impl::update_due(const Drift& all, Centre& c) const {
  const double wx = all.x1 - all.x0, wy = all.y1 - all.y0, room = outer_skin - skin;
  const bool refilter = !(all.reach <= skin_threshold());  // a grain left the skin/2 disc
  const bool sort = all.bad > 0 || (room > 0 ? !(wx * wx + wy * wy <= room * room) : refilter);
  // min and max are exact, so the centre is the same for any split of the grains.
  c.follow(all);
  if (sort || refilter) c.updated(sort);
  return sort ? kSort : refilter ? kRefilter : kNoUpdate;
}

void Simulation::Impl::scatter(std::size_t a, std::size_t e, double factor, int T, bool to_kicks) {
  if (to_kicks)
    scatter_kicks<true>(a, e, factor, T);
  else
    scatter_kicks<false>(a, e, factor, T);
}

// K[2k, 2k + 1] += (kx, ky)·IM[k]: one 16-byte read-modify-write (GCC's vector extension; two
// lanes, the same IEEE operations per lane). Shared by scatter_kicks and the time-skewed blocks.
inline void add_kick(double* __restrict K, const double* __restrict IM, std::int32_t k, double kx,
                     double ky) {
  typedef double Pair2 __attribute__((vector_size(16)));
  Pair2 acc;
  __builtin_memcpy(&acc, K + 2 * k, sizeof acc);
  acc += Pair2{kx, ky} * IM[k];
  __builtin_memcpy(K + 2 * k, &acc, sizeof acc);
}

void Simulation::Impl::add_kicks(const std::int32_t* __restrict TI, const std::int32_t* __restrict TJ,
                                 const double* __restrict FX, const double* __restrict FY, std::size_t nt,
                                 std::int32_t lo, std::int32_t hi, double factor) {
  double* __restrict K = kicks();
  const double* __restrict IM = inv_m.data();
  for (std::size_t q = 0; q < nt; ++q) {
    const std::int32_t i = TI[q], j = TJ[q];
    const double kx = factor * FX[q], ky = factor * FY[q];
    if (i >= lo && i < hi) add_kick(K, IM, i, kx, ky);
    if (j >= lo && j < hi) add_kick(K, IM, j, -kx, -ky);
  }
}

// Restrict pointers and one product per component: the same IEEE operations as
// v += (factor·F)·(1/m) written out per array, without reloads the aliasing rules would force.
// ToKicks: into the interleaved kick array, one 16-byte read-modify-write per grain (GCC's vector
// extension; two lanes, the same IEEE operations per lane); else straight into vx, vy.
template <bool ToKicks>
void Simulation::Impl::scatter_kicks(std::size_t a, std::size_t e, double factor, int T) {
  const std::int32_t lo = static_cast<std::int32_t>(a), hi = static_cast<std::int32_t>(e);
  double* __restrict VX = vx.data();
  double* __restrict VY = vy.data();
  double* __restrict K = kick.data();
  const double* __restrict IM = inv_m.data();
  const auto add = [&](std::int32_t k, double kx, double ky) {
    if constexpr (ToKicks) {
      add_kick(K, IM, k, kx, ky);
    } else {
      VX[k] += kx * IM[k];
      VY[k] += ky * IM[k];
    }
  };
  // Buffers in thread order, each in pair order: every grain sums its kicks in the global pair
  // order, whatever the thread count. Another thread's buffer (its range disjoint from this one)
  // is read only through its foreign list, which holds all of its pairs that can touch this range.
  for (int u = 0; u < T; ++u) {
    const Touch& tb = touch[u];
    const std::int32_t* __restrict TI = tb.i.data();
    const std::int32_t* __restrict TJ = tb.j.data();
    const double* __restrict FX = tb.fx.data();
    const double* __restrict FY = tb.fy.data();
    const bool only_foreign = tb.hi <= lo || tb.lo >= hi;
    const std::int32_t* __restrict FOREIGN = tb.foreign.data();
    const std::size_t nt = only_foreign ? tb.n_foreign : tb.n;
    for (std::size_t p = 0; p < nt; ++p) {
      const std::size_t q = only_foreign ? static_cast<std::size_t>(FOREIGN[p]) : p;
      const std::int32_t i = TI[q], j = TJ[q];
      const double kx = factor * FX[q], ky = factor * FY[q];
      if (i >= lo && i < hi) add(i, kx, ky);
      if (j >= lo && j < hi) add(j, -kx, -ky);
    }
  }
}

// One loop without branches over the touching pairs, so it vectorises (gathers in the AVX2 and
// AVX-512 clones): sqrt and division are correctly rounded in every lane, so the forces are the
// scalar loop's bit for bit.
template <bool SpeciesMasses, bool Clip>
std::int32_t Simulation::Impl::contact_forces(const TouchArrays& tb, std::size_t q0, std::size_t nt,
                                              const StateView& in) const {
  const double* __restrict VX = in.vx;
  const double* __restrict VY = in.vy;
  const double* __restrict R = r.data();
  const double* __restrict M = m.data();
  const std::int32_t* __restrict SP = sp.data();
  const double* __restrict DAMP = damping.data();
  const double* __restrict BETA = beta.data();
  const std::int32_t* __restrict TI = tb.i;
  const std::int32_t* __restrict TJ = tb.j;
  const double* __restrict DX = tb.dx;
  const double* __restrict DY = tb.dy;
  double* __restrict FX = tb.fx;
  double* __restrict FY = tb.fy;
  const double k_n = kn;
  const int nsp = ns;
  std::int32_t bad = -1;
#pragma omp simd reduction(max : bad)
  for (std::size_t q = q0; q < nt; ++q) {
    const std::int32_t i = TI[q], j = TJ[q];
    const double dx = DX[q], dy = DY[q];
    const double d = std::sqrt(dx * dx + dy * dy);
    const double delta = R[i] + R[j] - d;
    const bool runaway = delta > std::min(R[i], R[j]) || !(d > 0);
    bad = std::max(bad, runaway ? static_cast<std::int32_t>(q) : -1);
    const double inv_d = d > 0 ? 1.0 / d : 0.0;
    const double nx = dx * inv_d, ny = dy * inv_d;
    const double vn = (VX[i] - VX[j]) * nx + (VY[i] - VY[j]) * ny;
    const int pair = SP[i] * nsp + SP[j];
    double damp;
    if constexpr (SpeciesMasses) {
      damp = DAMP[pair];
    } else {
      const double m_red = M[i] * M[j] / (M[i] + M[j]);
      damp = BETA[pair] * std::sqrt(m_red);
    }
    double fn = k_n * delta - damp * vn;
    if constexpr (Clip) fn = std::max(fn, 0.0);
    FX[q] = fn * nx;
    FY[q] = fn * ny;
  }
  return bad;
}

std::size_t Simulation::Impl::touching_forces(const PairList& list, std::size_t k0, std::size_t k1,
                                              const TouchArrays& out, std::int32_t& bad, const StateView& in,
                                              bool no_shifts) const {
  const std::int32_t* __restrict PI = list.i.data();
  const std::int32_t* __restrict PJ = list.j.data();
  const double* __restrict SH = list.shift.data();
  const double* __restrict RC2 = list.contact2.data();
  // Distance test: touching_avx512 or touching_avx2 (pair_kernel). The portable one has two
  // passes: a branch-free one the compiler vectorises writes one byte per pair; a scan then skips
  // 8 pairs per zero word (7 % of the listed pairs touch in the caged state, 25 % in the sheared
  // one) and lists the touching ones in increasing pair order.
  const std::size_t len = k1 - k0;
  std::size_t nt = 0;
  (void)no_shifts;  // (read by the AVX-512 test only)
#if GRANMIX_X86_DISPATCH
  const TouchingOut to{out.i, out.j, out.dx, out.dy};
  if (pair_kernel == kAvx512) {
    nt = no_shifts ? touching_avx512<false>(PI, PJ, SH, RC2, xy.data(), k0, k1, to)
                   : touching_avx512<true>(PI, PJ, SH, RC2, xy.data(), k0, k1, to);
  } else if (pair_kernel == kAvx2) {
    nt = touching_avx2(PI, PJ, SH, RC2, xy.data(), k0, k1, to);
  } else
#endif
  {
    // From x and y, not xy: the compiler's strided loads of xy ran 4 % slower here (sheared
    // state, GRANMIX_PAIR_KERNEL=portable, 1 thread, 5 interleaved rounds: 1.13 vs 1.18·10⁸).
    const double* __restrict X = in.x;
    const double* __restrict Y = in.y;
    std::uint8_t* __restrict HIT = out.hit;
#pragma omp simd
    for (std::size_t k = k0; k < k1; ++k) {
      const std::int32_t i = PI[k], j = PJ[k];
      const double dx = X[i] - X[j] + SH[k], dy = Y[i] - Y[j];
      HIT[k - k0] = dx * dx + dy * dy < RC2[k];
    }
    nt = list_flagged(HIT, len, k0, out.idx, 0);
    const std::int32_t* __restrict IDX = out.idx;
    std::int32_t* __restrict TI = out.i;
    std::int32_t* __restrict TJ = out.j;
    double* __restrict DX = out.dx;
    double* __restrict DY = out.dy;
    for (std::size_t q = 0; q < nt; ++q) {
      const std::int32_t k = IDX[q], i = PI[k], j = PJ[k];
      TI[q] = i;
      TJ[q] = j;
      DX[q] = X[i] - X[j] + SH[k];
      DY[q] = Y[i] - Y[j];
    }
  }
  const int variant = (species_masses ? 2 : 0) + (p.contact.clip_attractive ? 1 : 0);
  bad = -1;
  std::size_t q0 = 0;  // the pairs the hand-written kernel leaves to the loop below
#if GRANMIX_X86_DISPATCH
  if (contact_avx512()) {
    q0 = nt;
    const ContactIn ci{in.vx,
                       in.vy,
                       sp.data(),
                       damping.data(),
                       pair_rsum.data(),
                       pair_rmin.data(),
                       ns,
                       kn,
                       p.contact.clip_attractive};
    bad = contact_forces_avx512(out.i, out.j, out.dx, out.dy, out.fx, out.fy, q0, ci);
  }
#endif
  std::int32_t rest;
  switch (variant) {
    case 3:
      rest = contact_forces<true, true>(out, q0, nt, in);
      break;
    case 2:
      rest = contact_forces<true, false>(out, q0, nt, in);
      break;
    case 1:
      rest = contact_forces<false, true>(out, q0, nt, in);
      break;
    default:
      rest = contact_forces<false, false>(out, q0, nt, in);
      break;
  }
  bad = std::max(bad, rest);
  return nt;
}

void Simulation::Impl::forces(int t, int T) {
  // Thread t tests the part of the list it built (rebuilt in this region), or, when the list is
  // whole (built outside the region, or merged because the thread count changed), an equal share
  // of it. Either way the touching pairs of threads 0 … T−1 in turn are the list's, in order.
  const bool own_part = nl.parts() == T;
  const PairList& list = nl.part(own_part ? t : 0);
  const std::size_t np = list.size();
  const std::size_t k0 = own_part ? 0 : np * t / T, k1 = own_part ? np : np * (t + 1) / T;
  Touch& tb = touch[t];
  std::int32_t bad = -1;
  const std::size_t nt = touching_forces(list, k0, k1, tb.arrays(), bad, state());
  tb.worst = bad >= 0 ? tb.i[static_cast<std::size_t>(bad)] : -1;
  tb.n = nt;
  // The pairs other threads' scatters need (none with one thread: its range is every grain).
  const auto range = particle_range(t, T);
  const auto lo = static_cast<std::int32_t>(range.first), hi = static_cast<std::int32_t>(range.second);
  std::size_t nf = 0;
  if (T > 1) {
    const std::int32_t* __restrict TI = tb.i.data();
    const std::int32_t* __restrict TJ = tb.j.data();
    std::int32_t* __restrict FOREIGN = tb.foreign.data();
    std::uint8_t* __restrict OUT = tb.hit.data();  // free again: one byte per touching pair
    // A vectorised flag pass, then the zero-word scan (few pairs cross a range boundary).
#pragma omp simd
    for (std::size_t q = 0; q < nt; ++q) OUT[q] = (TI[q] < lo) | (TI[q] >= hi) | (TJ[q] < lo) | (TJ[q] >= hi);
    nf = list_flagged(OUT, nt, 0, FOREIGN, 0);
  }
  tb.n_foreign = nf;
  tb.lo = lo;
  tb.hi = hi;
}

void Simulation::Impl::synced(std::vector<double>& svx, std::vector<double>& svy) const {
  svx.assign(vx.begin(), vx.end());
  svy.assign(vy.begin(), vy.end());
  for (const auto& tb : touch)
    for (std::size_t q = 0; q < tb.n; ++q) {
      const std::int32_t i = tb.i[q], j = tb.j[q];
      svx[i] += h * tb.fx[q] * inv_m[i];
      svy[i] += h * tb.fy[q] * inv_m[i];
      svx[j] -= h * tb.fx[q] * inv_m[j];
      svy[j] -= h * tb.fy[q] * inv_m[j];
    }
}

// ---- Time-skewed blocks (see Skew) ----

void Simulation::Impl::read_environment() {
  const char* env = std::getenv("GRANMIX_SKEW");
  const std::string want = env ? env : "";
  if (want == "on")
    skew.mode = 1;
  else if (want == "off")
    skew.mode = -1;
  else if (want.empty() || want == "auto")
    skew.mode = 0;
  else
    throw std::invalid_argument("GRANMIX_SKEW = '" + want + "': expected on, off or auto");
  if (const char* every = std::getenv("GRANMIX_EXTRA_REFILTERS")) {
    char tail = 0;
    if (std::sscanf(every, "%d%c", &extra_refilters, &tail) != 1 || extra_refilters < 1)
      throw std::invalid_argument(std::string("GRANMIX_EXTRA_REFILTERS = '") + every +
                                  "': expected a whole number of steps ≥ 1");
  }
  if (const char* shape = std::getenv("GRANMIX_SKEW_SHAPE")) {
    int g = 0, w = 0, l = 0;
    char tail = 0;
    if (std::sscanf(shape, "%d,%d,%d%c", &g, &w, &l, &tail) != 3 || g < 1 || w < 1 || l < 2 || l > 256)
      throw std::invalid_argument(std::string("GRANMIX_SKEW_SHAPE = '") + shape +
                                  "': expected G,W,L (cell columns per slab ≥ 1, slabs per tile ≥ 1, "
                                  "steps per block 2 ≤ L ≤ 256)");
    skew.columns = g;
    skew.width = w;
    skew.steps = l;
  }
}

// Auto: from 5·10⁴ grains. Below, one thread's arrays sit in the last-level cache and the plain
// loop is as fast or faster (fifteenth session, 10⁸ particle-steps per s, plain against skewed,
// three alternated runs each: 3.68–3.74 / 3.76–3.78 at 5·10⁴, 3.64–3.74 / 3.83–3.86 at 7·10⁴;
// at 2·10⁴ the tray is shorter than a first tile of the default shape).
bool Simulation::Impl::skew_wanted() const { return skew.mode > 0 || (skew.mode == 0 && n >= 50000); }

// Two threads: from 5·10⁵ grains one thread in time-skewed blocks is faster than two in the plain
// loop, which then waits on memory (this 2-core VM, fifteenth session, 10⁸ particle-steps per s,
// two plain threads against one skewed, two alternated runs: 4.49–4.53 / 3.64–3.67 at 3·10⁵,
// 3.94–3.99 / 3.60–3.63 at 4·10⁵, 3.52–3.60 / 3.69–3.73 at 5·10⁵; fourteenth session, ns per
// particle-step, 3.2 / 2.9 at 10⁶, 4.8 / 3.0 at 2·10⁶). GRANMIX_SKEW=on takes one thread at any
// size, off keeps the two.
bool Simulation::Impl::skew_instead_of_two() const {
  return skew.mode > 0 || (skew.mode == 0 && n >= 500000);
}

void Simulation::Impl::skew_layout() {
  Skew& k = skew;
  k.stale = false;
  k.usable = false;
  // Without room between the skins every list update is a cell rebuild, due by the plain loop's
  // own centre (update_due), which the blocks do not follow: the plain loop.
  if (nl.parts() != 1 || !(outer_skin > skin)) return;
  const int L = k.steps, W = k.width;
  k.nslab = nl.columns() / k.columns;
  // Tile 0, a trapezoid, needs 2L slabs for its last row; the others any W.
  k.first_width = std::max(W, 2 * L);
  if (k.nslab < k.first_width) return;  // a tray too short for this shape: the plain loop
  k.ntiles = 1 + (k.nslab - k.first_width) / W;
  const std::size_t ns_ = static_cast<std::size_t>(k.nslab);
  k.first.resize(ns_ + 1);
  for (int q = 0; q < k.nslab; ++q) k.first[static_cast<std::size_t>(q)] = nl.first_in_column(q * k.columns);
  k.first[ns_] = static_cast<std::int32_t>(n);
  k.edge.resize(ns_);
  for (int q = 0; q < k.nslab; ++q)
    k.edge[static_cast<std::size_t>(q)] =
        nl.first_in_column(q + 1 < k.nslab ? (q + 1) * k.columns - 1 : nl.columns() - 1);
  // A check of what the blocks rely on, once per outer list (every list filtered from it keeps
  // it): owners in slab order, partners in the owner's slab or the next one (periodically), the
  // next one only from the slab's last column (the edge: I reads only that tail of the previous
  // slab's contacts), and a periodic shift only on the last slab's pairs (the others' distance
  // test reads none).
  if (!k.outer_checked) {
    k.outer_checked = true;
    k.outer_fits = false;
    const PairList& outer = nl.outer_part(0);
    std::size_t sl = 0;
    for (std::size_t q = 0; q < outer.n; ++q) {
      const std::int32_t i = outer.i[q], j = outer.j[q];
      while (sl < ns_ && i >= k.first[sl + 1]) ++sl;
      if (sl >= ns_ || i < k.first[sl]) return;
      const bool own = j >= k.first[sl] && j < k.first[sl + 1];
      const bool next = sl + 1 < ns_ ? j >= k.first[sl + 1] && j < k.first[sl + 2] : j >= 0 && j < k.first[1];
      if (!own && !(next && i >= k.edge[sl])) return;
      if (sl + 1 < ns_ && outer.shift[q] != 0.0) return;
    }
    k.outer_fits = true;
  }
  if (!k.outer_fits) return;
  // Each slab's pairs: owners in slab order, so each slab's start by bisection.
  const PairList& list = nl.part(0);
  const std::int32_t* PI = list.i.data();
  k.pair0.resize(ns_ + 1);
  k.pair0[0] = 0;
  std::size_t most = 0;  // the largest slab's pairs
  for (std::size_t q = 1; q <= ns_; ++q) {
    const std::int32_t from = k.first[q];
    k.pair0[q] =
        q == ns_
            ? list.n
            : static_cast<std::size_t>(std::partition_point(PI + k.pair0[q - 1], PI + list.n,
                                                            [from](std::int32_t i) { return i < from; }) -
                                       PI);
    most = std::max(most, k.pair0[q] - k.pair0[q - 1]);
  }
  // The scratch area holds one row: at most W0 + W slabs (the last tile; tile 0 has W0 and F(last,
  // 0)), with touching pairs for a share of their listed pairs (doubled after it ran full; 7 %
  // touch in the bench workload, 25 % in the sheared Fig. 1a state), plus one slab's worst case.
  // The carry area, per row: up to K edges, tile 0's first slab and F(last, 0), a slab's share each.
  const std::size_t Lz = static_cast<std::size_t>(L);
  const double per_slab = static_cast<double>(list.n) / static_cast<double>(ns_);
  k.region = static_cast<std::size_t>(static_cast<double>(k.first_width + W + 2) * per_slab * k.touch_share +
                                      static_cast<double>(most)) +
             64;
  const std::size_t slab_share = static_cast<std::size_t>(per_slab * k.touch_share) + 8;
  k.carry_room = Lz * static_cast<std::size_t>(k.ntiles + 2) * slab_share + most + 64;
  // Grown with room to spare: the largest slab's pair count changes with every list update, and a
  // resize (reallocate, copy, zero: ≈ 4 ms for N = 5·10⁴) each time it grew cost 8 % of the step.
  const std::size_t all = k.region + k.carry_room;
  if (k.ti.size() < all) {
    for (auto* v : {&k.ti, &k.tj}) v->resize(all + all / 2);
    for (auto* v : {&k.tfx, &k.tfy}) v->resize(all + all / 2);
  }
  if (k.tdx.size() < k.region) {  // (separations: the scratch area only)
    for (auto* v : {&k.tdx, &k.tdy}) v->resize(k.region + k.region / 2);
  }
  if (k.idx.size() < most + 16) {
    k.idx.resize(most + most / 4 + 16);
    k.hit.assign(k.idx.size(), 0);
  }
  k.cursor = k.carried = 0;
  k.part.resize(Lz * ns_);
  for (auto* v : {&k.sx, &k.sy, &k.svx, &k.svy}) v->resize(n);
  k.row.resize(Lz);
  k.pcx.resize(Lz);
  k.pcy.resize(Lz);
  // The longest row: fewer than W0 + W slabs (tile 0's first row, the last tile's rows, a tile
  // spanning the tray; a longer one would use kick itself).
  {
    const std::size_t span = static_cast<std::size_t>(k.first_width + W);
    std::size_t most_row = 0;
    for (std::size_t q = 0; q < ns_; ++q)
      most_row = std::max(most_row, static_cast<std::size_t>(k.first[std::min(q + span, ns_)] - k.first[q]));
    if (row_kick.size() < 2 * most_row + 16) row_kick.assign(2 * most_row + 2 * most_row / 4 + 16, 0.0);
  }
  k.usable = true;
}

void Simulation::Impl::skew_forces(int s0, int s1, int t) {
  Skew& k = skew;
  if (k.failed || s1 <= s0) return;
  const std::size_t base = k.cursor;  // filled in the order of the row's runs
  const std::size_t k0 = k.pair0[static_cast<std::size_t>(s0)], k1 = k.pair0[static_cast<std::size_t>(s1)];
  if (base + (k1 - k0) + 8 > k.region) {  // maybe no room for the worst case (every pair touching)
    if (s1 - s0 > 1) {                    // then in halves, which land one after the other
      const int mid = s0 + (s1 - s0) / 2;
      skew_forces(s0, mid, t);
      skew_forces(mid, s1, t);
    } else {
      k.failed = k.arena_full = true;
    }
    return;
  }
  const TouchArrays out{k.ti.data() + base,  k.tj.data() + base,  k.tdx.data() + base, k.tdy.data() + base,
                        k.tfx.data() + base, k.tfy.data() + base, k.idx.data(),        k.hit.data()};
  std::int32_t bad = -1;
  // Row 0 reads the block's start from the spare arrays (see skew_block).
  const StateView in = t == 0 ? StateView{k.sx.data(), k.sy.data(), k.svx.data(), k.svy.data()} : state();
  // Only the last slab's pairs have shifts (checked in skew_layout).
  const std::size_t nt = touching_forces(nl.part(0), k0, k1, out, bad, in, s1 < k.nslab);
  if (bad >= 0) k.failed = true;  // the plain loop names it, at its step
  const Skew::Part run{base, static_cast<std::uint32_t>(nt), s0, s1};
  for (int sl = s0; sl < s1; ++sl)
    k.part[static_cast<std::size_t>(sl) * static_cast<std::size_t>(k.steps) + static_cast<std::size_t>(t)] =
        run;
  k.cursor += nt;
}

void Simulation::Impl::skew_carry(int sl, int t, bool edge_only) {
  Skew& k = skew;
  if (k.failed) return;
  const SlabPairs sp = skew_slab(sl, t, edge_only);
  const std::size_t cnt = sp.end - sp.begin, to = k.region + k.carried;
  if (k.carried + cnt > k.carry_room) {
    k.failed = k.arena_full = true;
    return;
  }
  std::copy_n(k.ti.data() + sp.begin, cnt, k.ti.data() + to);
  std::copy_n(k.tj.data() + sp.begin, cnt, k.tj.data() + to);
  std::copy_n(k.tfx.data() + sp.begin, cnt, k.tfx.data() + to);
  std::copy_n(k.tfy.data() + sp.begin, cnt, k.tfy.data() + to);
  k.part[static_cast<std::size_t>(sl) * static_cast<std::size_t>(k.steps) + static_cast<std::size_t>(t)] =
      Skew::Part{to, static_cast<std::uint32_t>(cnt), sl, sl + 1};
  k.carried += cnt;
}

Simulation::Impl::SlabPairs Simulation::Impl::skew_slab(int sl, int t, bool edge_only) const {
  const Skew& k = skew;
  const std::size_t sz = static_cast<std::size_t>(sl);
  const Skew::Part& run = k.part[sz * static_cast<std::size_t>(k.steps) + static_cast<std::size_t>(t)];
  const std::int32_t* OI = k.ti.data();
  std::size_t a = run.off, e = run.off + run.cnt;
  // From the run's nearer end (a slab's pairs are ≈ 5 in the bench workload).
  if (sl - run.s0 <= run.s1 - 1 - sl) {
    if (sl > run.s0)
      while (a < e && OI[a] < k.first[sz]) ++a;
    if (sl < run.s1 - 1) {
      std::size_t q = a;
      while (q < e && OI[q] < k.first[sz + 1]) ++q;
      e = q;
    }
  } else {
    if (sl < run.s1 - 1)
      while (e > a && OI[e - 1] >= k.first[sz + 1]) --e;
    if (sl > run.s0) {
      std::size_t q = e;
      while (q > a && OI[q - 1] >= k.first[sz]) --q;
      a = q;
    }
  }
  if (edge_only) {  // the pairs owned from the slab's last column on: those that reach the next slab
    std::size_t q = e;
    while (q > a && OI[q - 1] >= k.edge[sz]) --q;
    a = q;
  }
  return {a, e};
}

void Simulation::Impl::skew_integrate(int s0, int s1, int t, std::int64_t st) {
  Skew& k = skew;
  if (k.failed || s1 <= s0) return;
  const std::size_t lo = static_cast<std::size_t>(k.first[static_cast<std::size_t>(s0)]),
                    hi = static_cast<std::size_t>(k.first[static_cast<std::size_t>(s1)]);
  if (t == 0) k.saved = hi;  // slabs reach row 0 in order: xy differs from the start on a prefix
  // The kicks in global pair order: the slab before the range (its last column's pairs), then the
  // range's slabs in turn; slab 0 gets the last slab's pairs after its own (they come last in the
  // list).
  const auto add = [&](const SlabPairs& sp, std::size_t a, std::size_t e) {
    add_kicks(k.ti.data() + sp.begin, k.tj.data() + sp.begin, k.tfx.data() + sp.begin,
              k.tfy.data() + sp.begin, sp.end - sp.begin, static_cast<std::int32_t>(a),
              static_cast<std::int32_t>(e), dt);
  };
  // (From a multiple of 8 grains: the buffer's lines match the other arrays'.)
  const std::size_t from = lo / 8 * 8;
  if (2 * (hi - from) <= row_kick.size()) row_kick_from = static_cast<std::int64_t>(from);
  if (s0 > 0) add(skew_slab(s0 - 1, t, true), lo, hi);
  // Each run's slabs in the range in one add_kicks call: the same pairs in the same order.
  for (int sl = s0; sl < s1;) {
    const Skew::Part& run = k.part[static_cast<std::size_t>(sl) * static_cast<std::size_t>(k.steps) +
                                   static_cast<std::size_t>(t)];
    const int last = std::min(s1, run.s1) - 1;
    const SlabPairs first = skew_slab(sl, t, false);
    add({first.begin, last == sl ? first.end : skew_slab(last, t, false).end}, lo, hi);
    sl = last + 1;
  }
  // (A range that holds the last slab too, one tile spanning the tray, had them in the loop, last.)
  if (s0 == 0 && s1 < k.nslab) add(skew_slab(k.nslab - 1, t, true), 0, static_cast<std::size_t>(k.first[1]));
  const std::size_t tz = static_cast<std::size_t>(t);
  Drift d;
  const StateView start{k.sx.data(), k.sy.data(), k.svx.data(), k.svy.data()};
  integrate_dispatch(lo, hi, st + t, k.pcx[tz], k.pcy[tz], d, t == 0 ? &start : nullptr);
  row_kick_from = -1;
  k.row[tz].widen(d);
  if (d.bad > 0) k.failed = true;
}

void Simulation::Impl::skew_pass(std::int64_t st, int len) {
  Skew& k = skew;
  const int S = k.nslab, W = k.width, K = k.ntiles, W0 = k.first_width;
  k.failed = false;
  k.saved = 0;
  for (int t = 0; t < len; ++t) k.row[static_cast<std::size_t>(t)] = Drift::empty();
  k.carried = 0;
  // Within a row every F reads step t's positions and every I writes step t + 1's, so a row is
  // one call of each over consecutive slabs: F for the whole range, then I (the kicks per slab in
  // pair order).
  // Tile 0, a trapezoid on slabs [0, W0), W0 = max(W, 2L): row t integrates [t, W0 − t) and
  // computes F for [t − 1, W0 − t); row 0 first computes the last slab's F(S − 1, 0), before slab 0 moves
  // (the last tile skips it). Tile q ≥ 1 leans left, a parallelogram: row t integrates and computes F for [a
  // − t, b − t), the slabs on its left coming hot from tile q − 1, whose F(a − t − 1, t) it reads. The
  // periodic seam last: row t computes F for [S − t, S) and [0, t − 1) and integrates [S − t, S) and [0, t).
  // After each row, what later rows read goes to the carry area (see Skew).
  const auto tile = [&](int q) {
    const int a = q == 0 ? 0 : W0 + (q - 1) * W, b = q == K - 1 ? S : W0 + q * W;
    for (int t = 0; t < len && !k.failed; ++t) {
      const int lo = q == 0 ? t : a - t, hi = b - t;
      k.cursor = 0;
      if (t == 0 && q == 0) skew_forces(S - 1, S, 0);
      skew_forces(q == 0 && t > 0 ? t - 1 : lo, t == 0 && q == K - 1 ? hi - 1 : hi, t);
      skew_integrate(lo, hi, t, st);
      // F(S − 1, 0) for the last tile's row 0 (unless tile 0 is the last), F(t − 1, t) for the seam's.
      if (q == 0 && (t > 0 || K > 1)) skew_carry(t == 0 ? S - 1 : t - 1, t, false);
      if (q < K - 1 || t > 0) skew_carry(hi - 1, t, true);  // the next tile's or the seam's
    }
  };
  for (int q = 0; q < K && !k.failed; ++q) tile(q);
  for (int t = 1; t < len && !k.failed; ++t) {
    k.cursor = 0;
    skew_forces(S - t, S, t);
    skew_forces(0, t - 1, t);
    skew_integrate(S - t, S, t, st);
    skew_integrate(0, t, t, st);
  }
}

void Simulation::Impl::skew_swap() {
  x.swap(skew.sx);
  y.swap(skew.sy);
  vx.swap(skew.svx);
  vy.swap(skew.svy);
}

void Simulation::Impl::skew_undo() {
  Skew& k = skew;
  skew_swap();  // the block's start is back in x, y, vx, vy
  interleave_positions(0, k.saved);
  // kick is zero: every I(s, t) consumed what it summed.
  ++k.undone;
}

Simulation::Impl::SkewResult Simulation::Impl::skew_block(std::int64_t st, int len, Centre& centre) {
  Skew& k = skew;
  ++k.blocks;
  // The centre of step t extrapolated from the block's start; row 0's is exact (box + rate).
  for (int t = 0; t < len; ++t) {
    k.pcx[static_cast<std::size_t>(t)] = centre.box_x + centre.rate_x * (t + 1) - centre.ref_x;
    k.pcy[static_cast<std::size_t>(t)] = centre.box_y + centre.rate_y * (t + 1) - centre.ref_y;
  }
  // The block writes its first row into the spare arrays, which become x, y, vx, vy; the start
  // stays in the old ones (read by the first row, kept for an undo): no copy.
  skew_swap();
  k.arena_full = false;
  skew_pass(st, len);
  if (k.failed) {
    skew_undo();
    if (k.arena_full) {  // again with twice the room (a few times at most)
      k.touch_share *= 2;
      skew_layout();
      if (k.usable) return skew_block(st, len, centre);
    }
    return {0, kNoUpdate,
            len};  // a runaway overlap, a non-finite value (the plain loop names it), or no room
  }
  // Each step's list check in order, as update_due after the plain loop's integrate (its reach
  // about the extrapolated centre, which bounds the pairs' approach as any centre does).
  Centre c = centre;
  for (int t = 0; t < len; ++t) {
    const ListUpdate u = update_due(k.row[static_cast<std::size_t>(t)], c);
    if (u == kNoUpdate) continue;
    if (t == len - 1) {
      centre = c;
      skew_rates(len);
      return {len, u};  // (the update sets reach_now, and a cell rebuild spread_now, to 0)
    }
    // The forces of step t + 1 may lack a pair, or come before the plain loop's re-sort.
    skew_undo();
    return t >= 1 ? skew_block(st, t + 1, centre) : SkewResult{0, kNoUpdate, 1};  // (a plain step updates)
  }
  centre = c;
  skew_rates(len);
  return {len, kNoUpdate};
}

bool Simulation::Impl::refresh_touch() {
  forces(0, 1);
  for (int u = 1; u < nthreads; ++u) touch[static_cast<std::size_t>(u)].clear();
  touch_stale = false;
  return touch[0].worst < 0;
}

void check_pair_kernel_setting() { choose_pair_kernel(); }

Simulation::Simulation(const DemParams& p) : impl_(std::make_unique<Impl>()) {
  impl_->init(p, make_initial_configuration(p));
}

Simulation::Simulation(const DemParams& p, const Configuration& initial)
    : impl_(std::make_unique<Impl>()) {
  impl_->init(p, initial);
}

Simulation::~Simulation() = default;

void Simulation::advance(std::int64_t steps) {
  if (steps <= 0) return;
  Impl& S = *impl_;
  const std::int64_t step0 = S.step;
  std::int64_t done = 0;
  std::int32_t bad = -1;
  S.error.clear();
  int team = S.thread_limit > 0 ? std::min(S.thread_limit, S.nthreads) : S.nthreads;
  if (team == 2 && S.skew_instead_of_two()) team = 1;
#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    const int T = omp_get_num_threads();
    std::uint64_t& busy = S.busy[static_cast<std::size_t>(t)].ticks;
#pragma omp single
    {
      S.barrier.reset(T);
      if (S.nl.parts() > 1 && S.nl.parts() != T) {  // built by another team size
        S.nl.merge_parts();
        S.skew.stale = true;
        S.skew.outer_checked = false;
      }
      if (S.split.size() != static_cast<std::size_t>(T) + 1) S.split.clear();
      if (T != S.active_threads) {  // another team size (limit_threads, OpenMP's limits): other chunks
        S.active_threads = T;
        S.ensure_touch_capacity();
      }
    }
    double t_mark = 0;
    Impl::Centre centre = S.centre;  // every thread holds the same copy
    const bool skewing = T == 1 && S.skew_wanted();
    for (std::int64_t k = 0; k < steps; ++k) {
      const std::int64_t st = step0 + k;
      if (t == 0) t_mark = omp_get_wtime();
      if (skewing && steps - k >= 2) {      // one thread: t == 0
        if (S.skew.stale) S.skew_layout();  // after each list update
        const Impl::SkewPlan plan = S.skew_plan();
        const int len = static_cast<int>(std::min<std::int64_t>(plan.len, steps - k));
        const bool ready = S.skew.backoff == 0 && S.touch_recomputable && len >= 2;
        if (ready && S.skew.usable && plan.refilter) {
          // At the present positions: the steps before st are done (their forces are recomputed
          // by the block's first row).
          S.step = st;
          S.rebuild(0, 1, false);
          centre.updated(false);
          S.skew_layout();
          t_mark = omp_get_wtime();
        }
        if (ready && S.skew.usable) {  // (the refilter may have left the list unfit for blocks)
          const Impl::SkewResult r = S.skew_block(st, len, centre);
          S.tm.skewed_s += omp_get_wtime() - t_mark;
          if (r.steps > 0) {
            k += r.steps - 1;
            done = k;  // the last step counts once its forces are there, as in the plain loop
            // (The next block's first row or the plain loop computes them, and any runaway overlap.)
            S.touch_stale = true;
            if (r.update != Impl::kNoUpdate) {
              S.step = step0 + k + 1;
              S.rebuild(0, 1, r.update == Impl::kSort);
              if (!S.error.empty()) break;
            }
            done = k + 1;
            continue;
          }
          S.skew.backoff = r.plain;  // undone: the plain loop for a while
          t_mark = omp_get_wtime();
        }
      }
      if (S.skew.backoff > 0) --S.skew.backoff;
      if (S.touch_stale && !S.refresh_touch()) {  // the forces the plain loop had after the last step
        bad = S.touch[0].worst;
        break;
      }
      const auto range = S.particle_range(t, T);  // the split changes at rebuilds
      std::uint64_t work0 = busy_clock(T);
      // Kicks of every buffer (a previous call may have used more threads than this region got).
      S.scatter(range.first, range.second, S.dt, S.nthreads, true);
      S.integrate_dispatch(range.first, range.second, st, centre.x(), centre.y(),
                           S.drift[static_cast<std::size_t>(t)]);
      busy += busy_clock(T) - work0;
      S.barrier.wait();
      if (t == 0) {
        const double now = omp_get_wtime();
        S.tm.integrate_s += now - t_mark;
        t_mark = now;
      }
      Impl::ListUpdate u = S.update_due(T, centre);  // the same drifts: all update together
      if (u == Impl::kNoUpdate && S.extra_refilters > 0 && (st + 1) % S.extra_refilters == 0) {
        u = Impl::kRefilter;
        centre.updated(false);
      }
      if (u != Impl::kNoUpdate) {
        if (t == 0) S.step = st + 1;
        S.rebuild(t, T, u == Impl::kSort);
        if (!S.error.empty()) break;
        if (t == 0) t_mark = omp_get_wtime();
      } else if (skewing) {  // (one thread: drift[0] holds every grain)
        S.skew.reach_now = std::sqrt(S.drift[0].reach);
        S.skew.spread_now = S.drift[0].spread();
      }
      work0 = busy_clock(T);
      S.forces(t, T);
      busy += busy_clock(T) - work0;
      if (t == 0) S.touch_recomputable = true;
      if (t == 0)
        for (int u = T; u < S.nthreads; ++u) S.touch[u].clear();  // consumed above; not refilled here
      S.barrier.wait();
      if (t == 0) {
        S.tm.forces_s += omp_get_wtime() - t_mark;
        done = k + 1;
      }
      std::int32_t w = -1;
      for (int u = 0; u < T; ++u)
        if (S.touch[u].worst >= 0) w = S.touch[u].worst;
      if (w >= 0) {
        if (t == 0) bad = w;
        break;
      }
    }
    if (t == 0) {
      S.centre = centre;
      // After time-skewed blocks: the forces at the present positions, as the plain loop leaves them.
      if (S.touch_stale && bad < 0 && S.error.empty() && !S.refresh_touch()) bad = S.touch[0].worst;
    }
  }
  S.step = step0 + done;
  if (!S.error.empty()) throw NumericalError(S.error);
  if (bad >= 0) throw NumericalError(S.describe(bad, "runaway overlap δ > D_min/2"));
}

double Simulation::time() const { return impl_->time_at(impl_->step); }
std::int64_t Simulation::step() const { return impl_->step; }
double Simulation::dt() const { return impl_->dt; }
std::size_t Simulation::size() const { return impl_->n; }
int Simulation::threads() const { return impl_->nthreads; }
void Simulation::limit_threads(int n) {
  if (n < 0) throw std::invalid_argument("limit_threads: n must be >= 0");
  impl_->thread_limit = n;
}
void Simulation::set_thread_speeds(std::vector<double> speeds) {
  for (double v : speeds)
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument("set_thread_speeds: speeds must be finite and > 0");
  impl_->fixed_speed = std::move(speeds);
}

Simulation::Timings Simulation::timings() const {
  Timings out = impl_->tm;
  out.skewed_blocks = impl_->skew.blocks;
  out.skewed_undone = impl_->skew.undone;
  out.team = impl_->active_threads;
  const int T = impl_->split.empty() ? 1 : static_cast<int>(impl_->split.size()) - 1;
  for (int t = 0; t < T; ++t) {
    const auto range = impl_->particle_range(t, T);
    out.grain_share.push_back(static_cast<double>(range.second - range.first) / static_cast<double>(impl_->n));
  }
  return out;
}

Configuration Simulation::configuration() const {
  const Impl& S = *impl_;
  Configuration cfg;
  cfg.time = time();
  cfg.Lx = S.Lx;
  cfg.Ly = S.Ly;
  cfg.species_names = S.names;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  cfg.species.resize(S.n);
  cfg.x.resize(S.n); cfg.y.resize(S.n); cfg.vx.resize(S.n); cfg.vy.resize(S.n);
  cfg.radius.resize(S.n); cfg.mass.resize(S.n);
  for (std::size_t k = 0; k < S.n; ++k) {
    const std::size_t q = static_cast<std::size_t>(S.id[k]);
    double xw = S.x[k] - S.Lx * std::floor(S.x[k] / S.Lx);
    if (xw >= S.Lx) xw -= S.Lx;
    cfg.species[q] = S.sp[k];
    cfg.x[q] = xw;
    cfg.y[q] = S.y[k];
    cfg.vx[q] = svx[k];
    cfg.vy[q] = svy[k];
    cfg.radius[q] = S.r[k];
    cfg.mass[q] = S.m[k];
  }
  return cfg;
}

Simulation::SpeciesStats Simulation::stats() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  SpeciesStats out;
  out.mean_vx.assign(S.ns, 0.0);
  out.mean_vy.assign(S.ns, 0.0);
  out.kinetic_energy_per_grain.assign(S.ns, 0.0);
  std::vector<double> count(S.ns, 0.0);
  for (std::size_t k = 0; k < S.n; ++k) {
    const int q = S.sp[k];
    count[q] += 1;
    out.mean_vx[q] += svx[k];
    out.mean_vy[q] += svy[k];
    out.kinetic_energy_per_grain[q] += 0.5 * S.m[k] * (svx[k] * svx[k] + svy[k] * svy[k]);
  }
  for (int q = 0; q < S.ns; ++q)
    if (count[q] > 0) {
      out.mean_vx[q] /= count[q];
      out.mean_vy[q] /= count[q];
      out.kinetic_energy_per_grain[q] /= count[q];
    }
  out.delta_v = S.ns >= 2 ? out.mean_vx[0] - out.mean_vx[1] : 0.0;
  return out;
}

double Simulation::kinetic_energy() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  double e = 0;
  for (std::size_t k = 0; k < S.n; ++k) e += 0.5 * S.m[k] * (svx[k] * svx[k] + svy[k] * svy[k]);
  return e;
}

// Calls f(δ) for every listed touching pair (δ > 0 at the present positions).
template <class F>
void Simulation::Impl::each_overlap(F&& f) const {
  for (const auto& tb : touch)
    for (std::size_t q = 0; q < tb.n; ++q) {
      const std::int32_t i = tb.i[q], j = tb.j[q];
      double dx = x[i] - x[j];
      dx -= Lx * std::round(dx / Lx);
      const double dy = y[i] - y[j];
      const double delta = r[i] + r[j] - std::sqrt(dx * dx + dy * dy);
      if (delta > 0) f(delta);
    }
}

double Simulation::elastic_energy() const {
  double e = 0;
  impl_->each_overlap([&](double delta) { e += 0.5 * impl_->kn * delta * delta; });
  return e;
}

std::size_t Simulation::contacts() const {
  std::size_t n = 0;
  impl_->each_overlap([&](double) { ++n; });
  return n;
}

double Simulation::momentum_x() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  double P = 0;
  for (std::size_t k = 0; k < S.n; ++k) P += S.m[k] * svx[k];
  return P;
}

std::size_t Simulation::memory_bytes() const {
  const Impl& S = *impl_;
  std::size_t bytes = sizeof(Impl) + S.nl.memory_bytes();
  for (const auto* v :
       {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m, &S.inv_m, &S.c, &S.b, &S.s})
    bytes += v->capacity() * sizeof(double);
  for (const auto* v : {&S.x_gathered, &S.y_gathered, &S.vx_gathered, &S.vy_gathered, &S.scratch_d})
    bytes += v->capacity() * sizeof(double);
  bytes += (S.id_gathered.capacity() + S.sp_gathered.capacity()) * 4;
  bytes += (S.id.capacity() + S.sp.capacity() + S.order.capacity()) * 4;
  bytes += (S.kick.capacity() + S.row_kick.capacity() + S.xy.capacity()) * sizeof(double);
  for (const auto& tb : S.touch)
    bytes += (tb.idx.capacity() + tb.i.capacity() + tb.j.capacity() + tb.foreign.capacity()) * 4 +
             (tb.dx.capacity() + tb.dy.capacity() + tb.fx.capacity() + tb.fy.capacity()) * 8 +
             tb.hit.capacity();
  // The time-skewed blocks' spare state, pair areas and per-slab tables (when used).
  const Impl::Skew& k = S.skew;
  for (const auto* v : {&k.sx, &k.sy, &k.svx, &k.svy}) bytes += v->capacity() * sizeof(double);
  for (const auto* v : {&k.tdx, &k.tdy, &k.tfx, &k.tfy}) bytes += v->capacity() * sizeof(double);
  bytes +=
      (k.ti.capacity() + k.tj.capacity() + k.idx.capacity() + k.first.capacity() + k.edge.capacity()) * 4 +
      k.hit.capacity() + k.pair0.capacity() * 8 + k.part.capacity() * sizeof(Impl::Skew::Part);
  return bytes;
}

// ---- checkpoints: "GMXDEMCK", version, case hash, payload size, payload, FNV-1a 64 of all before.
namespace {
constexpr char kMagic[8] = {'G', 'M', 'X', 'D', 'E', 'M', 'C', 'K'};
// Version 2: the uniform noise became one kick every fourth step (third session); a version-1
// checkpoint would continue with other kicks than the run that wrote it, so it is refused.
// Version 3: the contact table is written as all i, all j, all fx, all fy. Version 2 wrote them
// per thread buffer, which the reader took for that layout only when one thread wrote it: a
// checkpoint of a multi-threaded run was refused as corrupt (or worse), so version 2 is refused.
// Version 4: the skin check's centre (box centre and its rate, 4 doubles) follows dt; without it
// a resumed run would rebuild its list at other steps than the run that wrote it.
// Version 5: the positions at the last cell rebuild (xout, yout) follow yref: the outer list is
// built from them and the list the forces read filtered from it at xref, yref.
// Version 6: the centre's box is that of the displacements since the last cell rebuild, and its
// centre at the last list update follows (2 doubles more).
constexpr std::uint32_t kVersion = 6;

std::uint64_t fnv1a(const char* data, std::size_t len) {
  std::uint64_t hsh = 0xcbf29ce484222325ull;
  for (std::size_t k = 0; k < len; ++k) {
    hsh ^= static_cast<unsigned char>(data[k]);
    hsh *= 0x100000001b3ull;
  }
  return hsh;
}

struct Writer {
  std::string buf;
  template <class T>
  void put(const T& v) { buf.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class V>
  void put_vec(const V& v, std::size_t n) {
    using T = typename V::value_type;
    buf.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
  }
};

struct Reader {
  const std::string& buf;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > buf.size()) throw CheckpointError("checkpoint: truncated payload");
    T v;
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class V>
  void get_vec(V& v, std::size_t n) {
    using T = typename V::value_type;
    if (pos + n * sizeof(T) > buf.size()) throw CheckpointError("checkpoint: truncated payload");
    v.resize(n);
    std::memcpy(v.data(), buf.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
};
}  // namespace

void Simulation::save_checkpoint(std::ostream& out, std::uint64_t case_hash) const {
  const Impl& S = *impl_;
  Writer w;
  w.buf.append(kMagic, 8);
  w.put(kVersion);
  w.put(case_hash);
  Writer pl;
  pl.put(static_cast<std::uint64_t>(S.n));
  pl.put(static_cast<std::uint32_t>(S.ns));
  pl.put(S.step);
  pl.put(S.t0);
  pl.put(S.dt);
  for (double v :
       {S.centre.box_x, S.centre.box_y, S.centre.rate_x, S.centre.rate_y, S.centre.ref_x, S.centre.ref_y})
    pl.put(v);
  pl.put_vec(S.id, S.n);
  pl.put_vec(S.sp, S.n);
  for (const auto* v : {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m})
    pl.put_vec(*v, S.n);
  std::uint64_t nt = 0;
  for (const auto& tb : S.touch) nt += tb.n;
  pl.put(nt);
  // All buffers' i, then all j, fx, fy (in thread order, as load_checkpoint reads them).
  for (const auto& tb : S.touch) pl.put_vec(tb.i, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.j, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.fx, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.fy, tb.n);
  w.put(static_cast<std::uint64_t>(pl.buf.size()));
  w.buf += pl.buf;
  w.put(fnv1a(w.buf.data(), w.buf.size()));
  out.write(w.buf.data(), static_cast<std::streamsize>(w.buf.size()));
  if (!out) throw CheckpointError("checkpoint: write failed");
}

void Simulation::load_checkpoint(std::istream& in, std::uint64_t case_hash) {
  Impl& S = *impl_;
  std::string head(8 + 4 + 8 + 8, '\0');
  if (!in.read(&head[0], static_cast<std::streamsize>(head.size())))
    throw CheckpointError("checkpoint: file too short");
  if (std::memcmp(head.data(), kMagic, 8) != 0) throw CheckpointError("checkpoint: bad magic (not a granmix DEM checkpoint)");
  std::uint32_t version;
  std::uint64_t hash, len;
  std::memcpy(&version, head.data() + 8, 4);
  std::memcpy(&hash, head.data() + 12, 8);
  std::memcpy(&len, head.data() + 20, 8);
  if (version != kVersion)
    throw CheckpointError("checkpoint: version " + std::to_string(version) + ", this build reads " +
                          std::to_string(kVersion));
  if (len > (std::uint64_t(1) << 40)) throw CheckpointError("checkpoint: corrupt length");
  std::string payload(len, '\0');
  std::uint64_t sum = 0;
  if (!in.read(&payload[0], static_cast<std::streamsize>(len)) ||
      !in.read(reinterpret_cast<char*>(&sum), sizeof sum))
    throw CheckpointError("checkpoint: truncated");
  const std::string all = head + payload;
  if (fnv1a(all.data(), all.size()) != sum) throw CheckpointError("checkpoint: checksum mismatch (corrupt file)");
  if (hash != case_hash)
    throw CheckpointError("checkpoint: written for another case (hash differs); start without --resume");
  Reader rd{payload};
  const auto n = rd.get<std::uint64_t>();
  const auto ns = rd.get<std::uint32_t>();
  if (ns != static_cast<std::uint32_t>(S.ns)) throw CheckpointError("checkpoint: species count differs");
  S.step = rd.get<std::int64_t>();
  S.t0 = rd.get<double>();
  const double dt = rd.get<double>();
  if (dt != S.dt) throw CheckpointError("checkpoint: written with another dt");
  for (double* v : {&S.centre.box_x, &S.centre.box_y, &S.centre.rate_x, &S.centre.rate_y, &S.centre.ref_x,
                    &S.centre.ref_y})
    *v = rd.get<double>();
  if (!std::isfinite(S.centre.box_x + S.centre.box_y + S.centre.rate_x + S.centre.rate_y + S.centre.ref_x +
                     S.centre.ref_y))
    throw CheckpointError("checkpoint: corrupt skin-check centre");
  S.n = n;
  rd.get_vec(S.id, n);
  rd.get_vec(S.sp, n);
  for (auto* v : {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m})
    rd.get_vec(*v, n);
  if (n == 0) throw CheckpointError("checkpoint: no grains");
  for (std::size_t k = 0; k < n; ++k)
    if (S.sp[k] < 0 || S.sp[k] >= S.ns || S.id[k] < 0 || static_cast<std::size_t>(S.id[k]) >= n ||
        !(S.r[k] > 0) || !(2 * S.r[k] <= S.Ly))
      throw CheckpointError("checkpoint: corrupt particle table");
  // The grains may differ from the ones this object was built with (run_dem resumes from a
  // placeholder instead of generating the initial state again): size the cells from them.
  double dmax = 0;
  for (std::size_t k = 0; k < n; ++k) dmax = std::max(dmax, 2 * S.r[k]);
  S.configure_list(dmax);
  S.split.clear();  // the grain count may differ
  S.setup_coefficients();
  S.kick.assign(2 * n, 0.0);
  S.xy.resize(2 * n);
  S.interleave_positions(0, n);
  // The outer list as built at the last cell rebuild, the forces' list as last filtered from it.
  S.nl.build(S.xout.data(), S.yout.data(), S.r.data(), n);
  S.nl.refilter_part(0, S.xref.data(), S.yref.data());
  S.skew.stale = true;
  S.skew.outer_checked = false;
  S.touch_recomputable = false;
  const auto nt = rd.get<std::uint64_t>();
  if (nt > S.nl.size()) throw CheckpointError("checkpoint: corrupt contact table");
  std::vector<std::int32_t> ti, tj;
  std::vector<double> fx, fy;
  rd.get_vec(ti, nt);
  rd.get_vec(tj, nt);
  rd.get_vec(fx, nt);
  rd.get_vec(fy, nt);
  for (std::size_t q = 0; q < nt; ++q)
    if (ti[q] < 0 || tj[q] < 0 || static_cast<std::size_t>(ti[q]) >= n || static_cast<std::size_t>(tj[q]) >= n)
      throw CheckpointError("checkpoint: corrupt contact table");
  S.ensure_touch_capacity(nt);
  for (auto& tb : S.touch) tb.clear();
  Impl::Touch& t0 = S.touch[0];
  std::copy(ti.begin(), ti.end(), t0.i.begin());
  std::copy(tj.begin(), tj.end(), t0.j.begin());
  std::copy(fx.begin(), fx.end(), t0.fx.begin());
  std::copy(fy.begin(), fy.end(), t0.fy.begin());
  t0.n = nt;
  // Computed by no thread: its range is all grains, so every scatter reads all of its pairs.
  t0.lo = 0;
  t0.hi = static_cast<std::int32_t>(n);
}

}  // namespace granmix
