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
// One thread on a large tray (≥ 5·10⁴ grains; ExecutionOptions::skew) runs the same steps in time-skewed
// blocks instead: several steps per pass over cache-sized tiles of cell columns, the same
// operations per grain in the same order, so the same results bit for bit (see Skew,
// skew_blocks.cpp). This file: the integration, the kicks' scatter and advance's scheduling.
#include <algorithm>
#include <cmath>
#include <limits>

#include "particles/philox.hpp"
#include "particles/philox_block.hpp"
#include "particles/simulation_state.hpp"

namespace granmix {

namespace {
// Elastic hard walls at lo and hi by reflection: mirror the position, point v_y away from the
// wall. A grain reflected while a contact force acts on it (y kick k = ky = dt F_y/m this step):
// the flip happens at the fraction f of the step along the straight path y_old → yn, and the
// exact motion under a constant force adds k(1 − 2f) to the flipped velocity. Without it a grain
// pressed on the wall gains or loses O(v F dt) energy per hit. Computed for every lane and
// selected, so the grain loop stays branch-free.
// A crossing grain starts inside (lo ≤ y_old ≤ hi, kept by the previous reflection), so
// f = (y_old − wall)/(y_old − yn) lies in [0, 1) without abs or clamps; in the other lanes it may
// be anything (even 0/0) and is discarded by the selects. (One reflection per step: a grain that
// crossed the whole gap Ly − 2R within one step, at a speed no sane run reaches, stays beyond a
// wall, and the next re-sort stops the run naming it.)
[[gnu::always_inline]] inline void reflect_at_walls(double y_old, double ky, double lo, double hi, double& yn,
                                                    double& vyn) {
  const double ay = std::fabs(vyn);
  const bool below = yn < lo;
  const bool crossed = below | (yn > hi);
  const double wall = below ? lo : hi;
  const double f = (y_old - wall) / (y_old - yn);
  const double corr = ky * (1.0 - 2.0 * f);
  vyn = crossed ? (below ? ay : -ay) + corr : vyn;
  yn = crossed ? 2.0 * wall - yn : yn;
}

// Exact standard normals (Box–Muller) from one Philox call on (grain id, step).
[[gnu::always_inline]] inline void gaussian_pair(std::uint32_t grain, std::uint32_t c1, std::uint32_t key,
                                                 double& n0, double& n1) {
  std::uint32_t o0, o1;
  Philox2x32::generate(grain, c1, key, o0, o1);
  const double rad = std::sqrt(-2.0 * std::log(open_uniform(o0)));
  const double ang = 2.0 * M_PI * (static_cast<double>(o1) * (1.0 / 4294967296.0));
  n0 = rad * std::cos(ang);
  n1 = rad * std::sin(ang);
}
}  // namespace

// Uniform kicks (the default): one Philox2x32-10 call per grain every fourth step (counter =
// (grain id, step/4), key = hash(seed, step/4 high bits)) gives two 32-bit words, one centred
// uniform per component, and that kick carries the variance of the four steps (setup_coefficients);
// the other three steps integrate without noise. This is the same SDE with the noise resolved at
// 4 dt = 24 μs instead of dt: over one drag time τ (≥ 3600 kicks for the paper's light grains,
// 1.5·10⁵ for the heavy ones) the kicks sum to a Gaussian of the OU variance, and within the four
// steps the variance deviates from G/(μm) by at most 1 − c⁶ ≈ 6 dt/τ (4·10⁻⁴ for the light grains).
// Quality: Philox2x32-10 passes TestU01 BigCrush (Salmon et al. 2011); distinct (id, step/4)
// counters give independent outputs. Tested by the equipartition (3 %) and kurtosis checks of
// tests/particles/test_tray.cpp; noise_distribution = "gaussian" draws exact normals every step.
// One vectorised loop over the grains (its length: the wall reflection written branch-free).
template <int N, bool Verlet, bool Split, bool Table>
void Simulation::Impl::integrate(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                 Drift& out, const StateView& from) {
  // Drive at the centre of the OU sub-step (ou_split) or at t_n (leapfrog).
  const double vt = tray_speed * std::sin(omega * (time_at(st) + (Verlet ? 0.0 : half_dt)));
  const std::uint64_t ctr =
      N == kUniform ? static_cast<std::uint64_t>(st) >> 2 : static_cast<std::uint64_t>(st);
  const std::uint32_t key = Philox2x32::step_key(p.seed, ctr);
  const std::uint32_t c1 = static_cast<std::uint32_t>(ctr);
  const double hs = Verlet ? dt : half_dt;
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
  const double* __restrict DECAY = decay.data();
  const double* __restrict TILT = tilt_kick.data();
  const double* __restrict NOISE = noise_kick.data();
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
        gaussian_pair(static_cast<std::uint32_t>(ID[i]), c1, key, n0, n1);
      }
      const double kx = K[2 * i], ky = K[2 * i + 1];  // this step's contact kicks
      K[2 * i] = 0.0;
      K[2 * i + 1] = 0.0;
      const double x_old = Split ? XI[i] : X[i], y_old = Split ? YI[i] : Y[i];
      const bool second = Table && SP[i] != 0;
      const double decay_i = Table ? (second ? k1.decay : k0.decay) : DECAY[i];
      const double tilt_i = Table ? (second ? k1.tilt_kick : k0.tilt_kick) : TILT[i];
      const double noise_i = Table ? (second ? k1.noise_kick : k0.noise_kick) : NOISE[i];
      const double ri = Table ? (second ? k1.radius : k0.radius) : R[i];
      const double vxo = (Split ? VXI[i] : VX[i]) + kx, vyo = (Split ? VYI[i] : VY[i]) + ky;
      const double vxn = vxo * decay_i + (1.0 - decay_i) * vt + tilt_i + noise_i * n0;
      double vyn = vyo * decay_i + noise_i * n1;
      // ou_split: half drift with the old velocity, OU step, half drift with the new one, as
      // x + (dt/2)(v_old + v_new); leapfrog: x + dt v_new.
      const double xn = Verlet ? x_old + hs * vxn : x_old + hs * (vxo + vxn);
      double yn = Verlet ? y_old + hs * vyn : y_old + hs * (vyo + vyn);
      reflect_at_walls(y_old, ky, ri, ly - ri, yn, vyn);
      X[i] = xn;
      Y[i] = yn;
      XY[2 * i] = xn;
      XY[2 * i + 1] = yn;
      VX[i] = vxn;
      VY[i] = vyn;
      const double ex = xn - XR[i], ey = yn - YR[i];
      const double fx = ex - cx, fy = ey - cy;
      reach = std::max(reach, fx * fx + fy * fy);
      bad = std::max(bad, ex == ex && ey == ey ? 0.0 : 1.0);  // the box would skip a NaN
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

template <bool Verlet, bool Split, bool Table>
void Simulation::Impl::integrate_noise(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                       Drift& out, const StateView& from) {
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
void Simulation::Impl::integrate_table(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                       Drift& out, const StateView& from) {
  if (species_masses && species_radii && ns <= 2)
    return integrate_noise<Verlet, Split, true>(a, e, st, cx, cy, out, from);
  return integrate_noise<Verlet, Split, false>(a, e, st, cx, cy, out, from);
}

// The vector loop's loads and stores on whole cache lines: a range that starts inside one (a
// time-skewed row, from a cell column's first grain; a second thread's range) integrates its
// first grains apart (GrainArray starts at a line; each grain's update is independent and the
// drift's max and min are exact, so the results are the same). At 5·10⁴ grains the plain loop
// took 2.6 ns per grain and step on aligned arrays and 3.0–3.3 with them one or two doubles off.
void Simulation::Impl::integrate_dispatch(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                          Drift& out, const StateView* from) {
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

void Simulation::Impl::integrate_range(std::size_t a, std::size_t e, std::int64_t st, double cx, double cy,
                                       Drift& out, const StateView* from) {
  const StateView none{};
  if (from)
    return verlet ? integrate_table<true, true>(a, e, st, cx, cy, out, *from)
                  : integrate_table<false, true>(a, e, st, cx, cy, out, *from);
  return verlet ? integrate_table<true, false>(a, e, st, cx, cy, out, none)
                : integrate_table<false, false>(a, e, st, cx, cy, out, none);
}

// (Called from other files too: a clone is called only from its own one.)
void Simulation::Impl::scatter(std::size_t a, std::size_t e, double factor, int T, bool to_kicks) {
  scatter_kernel(a, e, factor, T, to_kicks);
}

// The clones' VEX forms (vmovddup, three operands) and no range tests when one range holds every
// grain: 1–3 % more particle-steps/s in the sheared states (one thread, interleaved rounds).
void Simulation::Impl::scatter_kernel(std::size_t a, std::size_t e, double factor, int T, bool to_kicks) {
  if (to_kicks)
    scatter_kicks<true>(a, e, factor, T);
  else
    scatter_kicks<false>(a, e, factor, T);
}

// Restrict pointers and one product per component: the same IEEE operations as
// v += (factor·F)·(1/m) written out per array, without reloads the aliasing rules would force.
// ToKicks: into the interleaved kick array, one 16-byte read-modify-write per grain (GCC's vector
// extension; two lanes, the same IEEE operations per lane); else straight into vx, vy.
template <bool ToKicks>
__attribute__((always_inline)) inline void Simulation::Impl::scatter_kicks(std::size_t a, std::size_t e, double factor,
                                                                         int T) {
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
    if (lo == 0 && static_cast<std::size_t>(hi) == n) {  // every grain is this range's: no tests
      for (std::size_t q = 0; q < nt; ++q) {
        const std::int32_t i = TI[q], j = TJ[q];
        const double kx = factor * FX[q], ky = factor * FY[q];
        add(i, kx, ky);
        add(j, -kx, -ky);
      }
      continue;
    }
    for (std::size_t p = 0; p < nt; ++p) {
      const std::size_t q = only_foreign ? static_cast<std::size_t>(FOREIGN[p]) : p;
      const std::int32_t i = TI[q], j = TJ[q];
      const double kx = factor * FX[q], ky = factor * FY[q];
      if (i >= lo && i < hi) add(i, kx, ky);
      if (j >= lo && j < hi) add(j, -kx, -ky);
    }
  }
}

void Simulation::Impl::begin_region(int T) {
  barrier.reset(T);
  if (nl.parts() > 1 && nl.parts() != T) {  // built by another team size
    nl.merge_parts();
    skew.stale = true;
    skew.outer_checked = false;
  }
  if (split.size() != static_cast<std::size_t>(T) + 1) split.clear();
  if (T != active_threads) {  // another team size (limit_threads, OpenMP's limits): other chunks
    active_threads = T;
    ensure_touch_capacity();
  }
}

bool Simulation::Impl::plain_step(int t, int T, std::int64_t st, std::int64_t k, bool skewing, Centre& centre,
                                  double& t_mark, std::int64_t& done, std::int32_t& bad) {
  std::uint64_t& busy_ticks = busy[static_cast<std::size_t>(t)].ticks;
  const auto range = particle_range(t, T);  // the split changes at rebuilds
  std::uint64_t work0 = busy_clock(T);
  // Kicks of every buffer (a previous call may have used more threads than this region got).
  scatter(range.first, range.second, dt, nthreads, true);
  integrate_dispatch(range.first, range.second, st, centre.x(), centre.y(),
                     drift[static_cast<std::size_t>(t)]);
  busy_ticks += busy_clock(T) - work0;
  barrier.wait();
  if (t == 0) {
    const double now = omp_get_wtime();
    tm.integrate_s += now - t_mark;
    t_mark = now;
  }
  ListUpdate u = update_due(T, centre);  // the same drifts: all update together
  if (u == kNoUpdate && extra_refilters > 0 && (st + 1) % extra_refilters == 0) {
    u = kRefilter;
    centre.updated(false);
  }
  if (u != kNoUpdate) {
    if (t == 0) step = st + 1;
    rebuild(t, T, u == kSort);
    if (!error.empty()) return false;
    if (t == 0) t_mark = omp_get_wtime();
  } else if (skewing) {  // (one thread: drift[0] holds every grain)
    skew.reach_now = std::sqrt(drift[0].reach);
    skew.spread_now = drift[0].spread();
  }
  work0 = busy_clock(T);
  forces(t, T);
  busy_ticks += busy_clock(T) - work0;
  if (t == 0) touch_recomputable = true;
  if (t == 0)
    for (int u2 = T; u2 < nthreads; ++u2) touch[u2].clear();  // consumed above; not refilled here
  barrier.wait();
  if (t == 0) {
    tm.forces_s += omp_get_wtime() - t_mark;
    done = k + 1;
  }
  std::int32_t w = -1;
  for (int u2 = 0; u2 < T; ++u2)
    if (touch[u2].worst >= 0) w = touch[u2].worst;
  if (w >= 0) {
    if (t == 0) bad = w;
    return false;
  }
  return true;
}

void Simulation::advance(std::int64_t steps) {
  if (steps <= 0) return;
  Impl& S = *impl_;
  const std::int64_t step0 = S.step;
  std::int64_t done = 0;
  std::int32_t bad = -1;
  S.error.clear();
  int team = S.thread_limit > 0 ? std::min(S.thread_limit, S.nthreads) : S.nthreads;
  if (team == 2 && S.skew_instead_of_two()) team = 1;
  const std::uint64_t team_start = busy_clock(team);  // (0 on one thread)
#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    const int T = omp_get_num_threads();
#pragma omp single
    S.begin_region(T);
    double t_mark = 0;
    Impl::Centre centre = S.centre;  // every thread holds the same copy
    const bool skewing = T == 1 && S.skew_wanted();
    for (std::int64_t k = 0; k < steps; ++k) {
      const std::int64_t st = step0 + k;
      if (t == 0) t_mark = omp_get_wtime();
      if (skewing && steps - k >= 2) {  // one thread: t == 0
        const Impl::BlockStep block = S.try_skew_block(st, steps - k, centre, t_mark);
        if (block.steps > 0) {
          k += block.steps - 1;
          done = block.stop ? k : k + 1;
          if (block.stop) break;
          continue;
        }
      }
      if (S.skew.backoff > 0) --S.skew.backoff;
      if (S.touch_stale && !S.refresh_touch()) {  // the forces the plain loop had after the last step
        bad = S.touch[0].worst;
        break;
      }
      if (!S.plain_step(t, T, st, k, skewing, centre, t_mark, done, bad)) break;
    }
    if (t == 0) {
      S.centre = centre;
      // After time-skewed blocks: the forces at the present positions, as the plain loop leaves them.
      if (S.touch_stale && bad < 0 && S.error.empty() && !S.refresh_touch()) bad = S.touch[0].worst;
    }
  }
  S.tm.team_ticks += busy_clock(team) - team_start;
  S.step = step0 + done;
  if (!S.error.empty()) throw NumericalError(S.error);
  if (bad >= 0) throw NumericalError(S.describe(bad, "runaway overlap δ > D_min/2"));
}

}  // namespace granmix
