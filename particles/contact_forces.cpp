// The contact law and the distance test of the listed pairs: the linear spring-dashpot
// f = kn δ n − γ_n m_red v_n on the touching pairs (contact_forces, and its hand-written AVX-512
// version contact_forces_avx512), found among the listed pairs by a branch-free distance test
// (the portable loop, touching_avx512, touching_avx2; pair_simd.hpp). Every kernel does the same
// IEEE operations in the same order, so each gives the same forces bit for bit; the kernel in use
// is chosen once at init from the CPU and ExecutionOptions::pair_kernel (resolve_pair_kernel).
// To change the contact law: contact_forces below (the generic loop, which every build runs), its
// AVX-512 twin contact_round8, and the per-species-pair damping table (damping_per_root_mass,
// setup_coefficients in simulation_setup.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "particles/simulation_state.hpp"

namespace granmix {

namespace {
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
// shifts (all zero; + 0.0 is still added, so that the separations are the portable loop's bits).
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
  const double* __restrict r;     // the grains' radii when they differ within a species, else null
  int ns;
  double kn;
  bool clip;
};

// GCC 12 warns about the _mm512_undefined_pd() inside its own sqrt, min and max intrinsics.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// One round of contact_forces_avx512: pairs q … q + 7 (the lanes of `valid`), members ti, tj,
// separations dx, dy; forces to FX, FY (valid lanes); bad: the last runaway pair, if any.
// SpeciesRadii false (polydisperse species): R_i + R_j and min(R_i, R_j) from the grains' radii,
// the sum as the generic loop forms it.
struct ContactTables {
  __m512d damp_lo, damp_hi, rsum_lo, rsum_hi, rmin_lo, rmin_hi;
};
template <bool SpeciesRadii>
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
  __m512d rsum, rm;
  if constexpr (SpeciesRadii) {
    rsum = _mm512_permutex2var_pd(tb.rsum_lo, pair, tb.rsum_hi);
    rm = _mm512_permutex2var_pd(tb.rmin_lo, pair, tb.rmin_hi);
  } else {
    const __m512d ri = gather8(in.r, ti), rj = gather8(in.r, tj);
    rsum = _mm512_add_pd(ri, rj);
    rm = _mm512_min_pd(ri, rj);  // positive finite radii: the min whatever the operand order
  }
  const __m512d delta = _mm512_sub_pd(rsum, d);
  const __mmask8 positive = _mm512_cmp_pd_mask(d, zero, _CMP_GT_OQ);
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

// The force loop of contact_forces<true, Clip> for grains that all have their species' mass, for
// the touching pairs [0, nt), eight per round (the last round masked: the compiler's loop for a
// last few pairs per call took 1 % of a time-skewed step, which calls this once per run of
// slabs). The damping, and with SpeciesRadii R_i + R_j and min(R_i, R_j), are lookups by species
// pair in registers (R_a + R_b is the sum the compiler's loop forms from R[i] and R[j]): three of
// the loop's nine gathers (8 scalar loads and inserts each in GCC's code) fewer. Polydisperse
// species (the Fig. 3 scenes) load the two radii instead: the compiler's loop, with hardware
// gathers, took 2.3 ns per contact in the densest Fig. 3a point. The same IEEE operations
// otherwise, in the same order: the same forces bit for bit. Returns the last runaway pair
// (δ > min(R_i, R_j) or d = 0), or −1.
template <bool SpeciesRadii>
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
    contact_round8<SpeciesRadii>(in, tb, q, TI + q, TJ + q, _mm512_loadu_pd(DX + q), _mm512_loadu_pd(DY + q),
                                 0xff, FX, FY, bad);
  if (q < nt) {  // the last pairs; the other lanes read grain 0 and a zero separation
    const __mmask8 valid = static_cast<__mmask8>((1u << (nt - q)) - 1);
    alignas(32) std::int32_t ti[8] = {}, tj[8] = {};
    std::copy(TI + q, TI + nt, ti);
    std::copy(TJ + q, TJ + nt, tj);
    contact_round8<SpeciesRadii>(in, tb, q, ti, tj, _mm512_maskz_loadu_pd(valid, DX + q),
                                 _mm512_maskz_loadu_pd(valid, DY + q), valid, FX, FY, bad);
  }
  return bad;
}
#pragma GCC diagnostic pop

// Two grains' (x, y) in one register.
__attribute__((target("avx2"), always_inline)) inline __m256d load2(const double* __restrict XY,
                                                                    std::int32_t a, std::int32_t b) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(a))),
                              _mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(b)), 1);
}

// The same with AVX2, four pairs per round; the touching lanes by a table of lane orders.
__attribute__((target("avx2"))) std::size_t touching_avx2(const std::int32_t* __restrict PI,
                                                          const std::int32_t* __restrict PJ,
                                                          const double* __restrict SH,
                                                          const double* __restrict RC2,
                                                          const double* __restrict XY, std::size_t k0,
                                                          std::size_t k1, const TouchingOut& out) {
  std::int32_t* __restrict OI = out.i;
  std::int32_t* __restrict OJ = out.j;
  double* __restrict ODX = out.dx;
  double* __restrict ODY = out.dy;
  // For each 4-bit mask of touching lanes, those lanes in increasing order (then padding), as
  // 32-bit lanes of the 4 indices and as pairs of 32-bit halves of the 4 doubles.
  alignas(16) static const std::int32_t lanes[16][4] = {
      {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
      {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
      {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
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
    const __m256d dx =
        _mm256_add_pd(_mm256_permute4x64_pd(_mm256_unpacklo_pd(d0, d1), 0xD8), _mm256_loadu_pd(SH + k));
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
}  // namespace

// The fastest distance-test kernel this CPU runs, or the one asked for (one the CPU lacks falls
// back to the portable loop: the results are the same).
int Simulation::Impl::resolve_pair_kernel(PairKernel want) {
#if GRANMIX_X86_DISPATCH
  const bool has512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                      __builtin_cpu_supports("avx512dq");
  const bool has2 = __builtin_cpu_supports("avx2");
  if (want == PairKernel::fastest) return has512 ? kAvx512 : has2 ? kAvx2 : kPortable;
  if (want == PairKernel::avx512 && has512) return kAvx512;
  if (want == PairKernel::avx2 && has2) return kAvx2;
#else
  (void)want;
#endif
  return kPortable;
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
  return touching_forces_kernel(list, k0, k1, out, bad, in, no_shifts);
}

void Simulation::Impl::forces(int t, int T) { forces_kernel(t, T); }

std::size_t Simulation::Impl::touching_forces_kernel(const PairList& list, std::size_t k0, std::size_t k1,
                                                     const TouchArrays& out, std::int32_t& bad,
                                                     const StateView& in, bool no_shifts) const {
  // Distance test: touching_avx512 or touching_avx2 (pair_kernel), else the portable loop.
  std::size_t nt = 0;
  (void)no_shifts;  // (read by the AVX-512 test only)
#if GRANMIX_X86_DISPATCH
  const TouchingOut to{out.i, out.j, out.dx, out.dy};
  const std::int32_t* PI = list.i.data();
  const std::int32_t* PJ = list.j.data();
  const double* SH = list.shift.data();
  const double* RC2 = list.contact2.data();
  if (pair_kernel == kAvx512) {
    nt = no_shifts ? touching_avx512<false>(PI, PJ, SH, RC2, xy.data(), k0, k1, to)
                   : touching_avx512<true>(PI, PJ, SH, RC2, xy.data(), k0, k1, to);
  } else if (pair_kernel == kAvx2) {
    nt = touching_avx2(PI, PJ, SH, RC2, xy.data(), k0, k1, to);
  } else
#endif
  {
    nt = touching_portable(list, k0, k1, out, in);
  }
  bad = contact_law(out, nt, in);
  return nt;
}

// Two passes: a branch-free one the compiler vectorises writes one byte per pair; a scan then
// skips 8 pairs per zero word (7 % of the listed pairs touch in the caged state, 25 % in the
// sheared one) and lists the touching ones in increasing pair order.
std::size_t Simulation::Impl::touching_portable(const PairList& list, std::size_t k0, std::size_t k1,
                                                const TouchArrays& out, const StateView& in) const {
  const std::int32_t* __restrict PI = list.i.data();
  const std::int32_t* __restrict PJ = list.j.data();
  const double* __restrict SH = list.shift.data();
  const double* __restrict RC2 = list.contact2.data();
  const std::size_t len = k1 - k0;
  // From x and y, not xy: the compiler's strided loads of xy ran 4 % slower here (sheared
  // state, the portable kernel, 1 thread, 5 interleaved rounds: 1.13 vs 1.18·10⁸).
  const double* __restrict X = in.x;
  const double* __restrict Y = in.y;
  std::uint8_t* __restrict HIT = out.hit;
#pragma omp simd
  for (std::size_t k = k0; k < k1; ++k) {
    const std::int32_t i = PI[k], j = PJ[k];
    const double dx = X[i] - X[j] + SH[k], dy = Y[i] - Y[j];
    HIT[k - k0] = dx * dx + dy * dy < RC2[k];
  }
  const std::size_t nt = list_flagged(HIT, len, k0, out.idx, 0);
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
  return nt;
}

// The forces of the touching pairs [0, nt) of out: contact_forces_avx512 where it applies, else
// the generic loop in the variant of the species masses and the clipping.
std::int32_t Simulation::Impl::contact_law(const TouchArrays& out, std::size_t nt,
                                           const StateView& in) const {
  const int variant = (species_masses ? 2 : 0) + (p.contact.clip_attractive ? 1 : 0);
  std::int32_t bad = -1;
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
                       species_radii ? nullptr : r.data(),
                       ns,
                       kn,
                       p.contact.clip_attractive};
    bad = species_radii ? contact_forces_avx512<true>(out.i, out.j, out.dx, out.dy, out.fx, out.fy, q0, ci)
                        : contact_forces_avx512<false>(out.i, out.j, out.dx, out.dy, out.fx, out.fy, q0, ci);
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
  return std::max(bad, rest);
}

void Simulation::Impl::forces_kernel(int t, int T) {
  // Thread t tests the part of the list it built (rebuilt in this region), or, when the list is
  // whole (built outside the region, or merged because the thread count changed), an equal share
  // of it. Either way the touching pairs of threads 0 … T−1 in turn are the list's, in order.
  const bool own_part = nl.parts() == T;
  const PairList& list = nl.part(own_part ? t : 0);
  const std::size_t np = list.size();
  const std::size_t k0 = own_part ? 0 : np * t / T, k1 = own_part ? np : np * (t + 1) / T;
  Touch& tb = touch[t];
  std::int32_t bad = -1;
  const std::size_t nt = touching_forces_kernel(list, k0, k1, tb.arrays(), bad, state(), false);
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

}  // namespace granmix
