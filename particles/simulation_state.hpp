// The DEM's per-grain state and the step loop's bookkeeping (Simulation::Impl), shared by the
// particles/ sources that implement Simulation; not public API (include particles/simulation.hpp).
// Which file holds what: docs/ARCHITECTURE.md, "particles".
#pragma once
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "particles/grain_array.hpp"
#include "particles/kernel_clones.hpp"
#include "particles/neighbour_list.hpp"
#include "particles/pair_simd.hpp"
#include "particles/simulation.hpp"
#include "particles/spin_barrier.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <x86intrin.h>
#endif

namespace granmix {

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

// K[2k, 2k + 1] += (kx, ky)·IM[k]: one 16-byte read-modify-write (GCC's vector extension; two
// lanes, the same IEEE operations per lane). Shared by scatter_kicks and the time-skewed blocks.
inline void add_kick(double* __restrict K, const double* __restrict IM, std::int32_t k, double kx,
                     double ky) {
  typedef double Pair2 __attribute__((vector_size(16)));
  Pair2 acc;
  double* const at = K + 2 * static_cast<std::ptrdiff_t>(k);
  __builtin_memcpy(&acc, at, sizeof acc);
  acc += Pair2{kx, ky} * IM[k];
  __builtin_memcpy(at, &acc, sizeof acc);
}

struct Simulation::Impl {
  enum Noise { kNoNoise = 0, kUniform = 1, kGaussian = 2 };
  // The distance-test kernel in use (ExecutionOptions::pair_kernel resolved against the CPU).
  enum Kernel { kPortable = 0, kAvx2 = 1, kAvx512 = 2 };

  DemParams p;
  std::vector<std::string> names;
  int ns = 0;
  std::size_t n = 0;
  int nthreads = 1;
  int active_threads = 1;  // threads the last parallel region really got (sizes the contact buffers)
  int thread_limit = 0;    // limit_threads: the team asked of the next advance calls (0: nthreads)
  // The distance test: touching_avx512 or touching_avx2 when the CPU has them, else the portable
  // loop (p.execution.pair_kernel may force one, for tests and benchmarks). Results are the same
  // bit for bit.
  int pair_kernel = kPortable;
  // p.execution.extra_refilters (a check that refilters change no result): the plain loop also
  // refilters the list after every step st with (st + 1) % N = 0; 0: none.
  int extra_refilters = 0;
  double dt = 0, half_dt = 0, Lx = 0, Ly = 0, kn = 0, skin = 0, outer_skin = 0, t0 = 0;
  double tray_speed = 0;  // cm/s, peak tray speed 2πAν
  double omega = 0;       // rad/s, the tray's angular frequency
  double tilt_accel = 0;  // cm/s², g sinθ
  std::int64_t step = 0;
  int noise = kUniform;
  bool verlet = false;

  // Per particle, in the current cell-sorted order. Per step the velocity update is
  // v ← decay v + (1 − decay) v_tray + tilt_kick + noise_kick ξ (x only gets the drive and tilt):
  // decay = exp(−dt μ/m) (ou_split) or 1 − dt μ/m (verlet), see setup_coefficients.
  GrainArray<double> x, y, vx, vy, xref, yref, r, m, inv_m, decay, tilt_kick, noise_kick;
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
  std::vector<double> beta;  // per species pair: γ_n m_red = beta·√m_red (see damping_per_root_mass)
  // When every grain has its species' mass (the paper; not with mass ∝ D² or a file's own masses)
  // γ_n m_red is a per-pair-of-species constant: no division or square root per contact.
  bool species_masses = false;
  std::vector<double> damping;  // per species pair: beta·√m_red, valid when species_masses
  // Per species pair, valid when species_radii: R_a + R_b and min(R_a, R_b).
  std::vector<double> pair_rsum, pair_rmin;
  // Each species' m, 1/m, decay, tilt_kick, noise_kick (valid when species_masses) and radius (when
  // species_radii: every grain has its species' radius, no polydispersity): the rebuild fills the per-grain
  // arrays from these instead of permuting them (5–6 of its 12 permuted arrays). The same
  // values bit for bit: every grain's were computed from the same mass and species.
  bool species_radii = false;
  struct SpeciesConstants {
    double mass = 0, inv_m = 0, decay = 0, tilt_kick = 0, noise_kick = 0, radius = 0;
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
  // Whether contact_forces_avx512 runs: every grain has its species' mass, and the species-pair
  // tables fit in two registers.
  bool contact_avx512() const {
    return GRANMIX_X86_DISPATCH && pair_kernel == kAvx512 && species_masses && ns * ns <= 16;
  }
  void setup_coefficients();
  static int resolve_pair_kernel(PairKernel want);  // a Kernel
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
  // rebuild's phases (list_update.cpp): thread 0's bookkeeping of a list update; the refilter;
  // the wrap and cell assignment of thread t's old range, then thread 0's sort by cell and new
  // split (false: a grain is not finite, error is set); the gather of the state into the new
  // order, of the per-grain properties that are not their species', and of those that are.
  void note_list_update(bool sort);
  void refilter(int t, int T);
  bool wrap_and_assign_cells(int t, int T);
  void sort_and_split(int T);
  void gather_range(std::size_t a, std::size_t e);
  void permute_grain_properties(std::size_t a, std::size_t e, int T);
  void species_properties(std::size_t a, std::size_t e);
  // A barrier of the T threads whose last thread runs f (with one thread, just f).
  template <class F>
  void sync_then(int T, F&& f) {
    if (T > 1)
      barrier.wait(f);
    else
      f();
  }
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
  // paper): R, decay, tilt_kick, noise_kick per lane from the species table by a select on the species
  // instead of from the per-grain arrays (the same values bit for bit, see setup_coefficients; 4 loads fewer
  // per grain, and 28 bytes per grain fewer through memory on large trays).
  template <int N, bool Verlet, bool Split, bool Table>
  GRANMIX_KERNEL void integrate(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                Drift& out, const StateView& from);
  template <bool Verlet, bool Split, bool Table>
  void integrate_noise(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView& from);
  template <bool Verlet, bool Split>
  void integrate_table(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView& from);
  // from: null to update x, y, vx, vy in place; else read the old state there (see integrate).
  void integrate_dispatch(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                          const StateView* from = nullptr);
  void integrate_range(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy, Drift& out,
                       const StateView* from);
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
  GRANMIX_KERNEL void scatter_kernel(std::size_t a, std::size_t e, double factor, int T, bool to_kicks);
  template <bool ToKicks>
  inline void scatter_kicks(std::size_t a, std::size_t e, double factor, int T);
  // The kicks factor·F/m of the touching pairs [0, nt) onto the grains [lo, hi), in pair order,
  // into kick (as scatter_kicks<true> does for one buffer).
  void add_kicks(const std::int32_t* TI, const std::int32_t* TJ, const double* FX, const double* FY,
                 std::size_t nt, std::int32_t lo, std::int32_t hi, double factor);
  // forces and touching_forces are called from other files: GCC's target_clones functions can be
  // called only from their own translation unit, so these plain functions call the clones.
  void forces(int t, int T);
  GRANMIX_KERNEL void forces_kernel(int t, int T);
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
  std::size_t touching_forces(const PairList& list, std::size_t k0, std::size_t k1, const TouchArrays& out,
                              std::int32_t& bad, const StateView& in, bool no_shifts = false) const;
  GRANMIX_KERNEL std::size_t touching_forces_kernel(const PairList& list, std::size_t k0, std::size_t k1,
                                                    const TouchArrays& out, std::int32_t& bad,
                                                    const StateView& in, bool no_shifts) const;
  // touching_forces' portable distance test (the touching pairs into out; returns their count) and
  // its contact law (the forces of out's pairs [0, nt); returns the last runaway pair, or −1).
  GRANMIX_KERNEL std::size_t touching_portable(const PairList& list, std::size_t k0, std::size_t k1,
                                               const TouchArrays& out, const StateView& in) const;
  GRANMIX_KERNEL std::int32_t contact_law(const TouchArrays& out, std::size_t nt, const StateView& in) const;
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
    SkewMode mode = SkewMode::automatic;      // p.execution.skew
    int columns = 8, width = 32, steps = 64;  // G, W, L (p.execution.skew_shape; bench/README)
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
    GrainArray<double> sx, sy, svx, svy;  // spare x, y, vx, vy: the block's start during a block
    std::size_t saved = 0;                // grains [0, saved) have moved in this block
    std::vector<Drift> row;               // per step: flags, box, reach about (pcx, pcy)
    std::vector<double> pcx, pcy;         // per step: the extrapolated centre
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
  SkewPlan skew_plan() const;
  // The growth per step of the reach (Spread: the spread) over the second half of the last
  // block's rows (len ≥ 8).
  template <bool Spread>
  double row_slope(int len) const;
  bool skew_wanted() const;          // for one thread
  bool skew_instead_of_two() const;  // one thread in blocks instead of a team of two
  void skew_layout();
  // skew_layout's parts: whether the outer list holds what the blocks rely on (owners in slab
  // order, partners in the owner's slab or, from its last column, the next one; shifts only on
  // the last slab's pairs), and the slabs' pair ranges and the pair areas' sizes.
  bool skew_outer_fits() const;
  void skew_size_areas();
  struct SkewResult {
    int steps = 0;                  // steps advanced (0: none, run the plain loop)
    ListUpdate update = kNoUpdate;  // the list update due now (the block's last step asked)
    int plain = 0;                  // with steps = 0: plain steps to run before the next block
  };
  SkewResult skew_block(std::int64_t st, int len, Centre& centre);
  // After a block of len steps: the reach and spread after it, and their rates (len ≥ 8).
  void skew_rates(int len);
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

  // The scheduling of advance (simulation.cpp). The team's setup at the start of a parallel
  // region of T threads (thread 0 alone).
  void begin_region(int T);
  // One thread: a time-skewed block from step st when one is due and can run, at most `left`
  // steps. steps: the steps it advanced (0: run a plain step instead); stop: a list update after
  // it failed (error is set).
  struct BlockStep {
    std::int64_t steps = 0;
    bool stop = false;
  };
  BlockStep try_skew_block(std::int64_t st, std::int64_t left, Centre& centre, double& t_mark);
  // Thread t of T: one plain step st (kicks and integration, the list update it needs, forces).
  // Thread 0 keeps the timings (t_mark) and sets done = k + 1 once the forces are there. False
  // when the call must stop: error is set, or bad names a runaway overlap.
  bool plain_step(int t, int T, std::int64_t st, std::int64_t k, bool skewing, Centre& centre, double& t_mark,
                  std::int64_t& done, std::int32_t& bad);
  // Thread 0 at the end of init: the forces at the initial state (the stored velocities then are
  // v − (dt/2) F/m, so the first kick gives v + (dt/2) F/m).
  void initial_forces();
  // Reads the grains of cfg into the per-grain arrays; returns their largest diameter.
  double load_grains(const Configuration& cfg);
  double time_at(std::int64_t st) const { return t0 + static_cast<double>(st) * dt; }
  std::string describe(std::int32_t k, const std::string& what) const;
};

}  // namespace granmix
