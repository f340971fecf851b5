// Time-skewed blocks (see Skew in simulation_state.hpp): the plan of the next block, the pass of
// a block over the tiles of slabs (the distance test and forces F, the kicks and integration I,
// slab by slab and step by step), its list checks at the end, and the undo of a failed block.
#include <algorithm>
#include <cmath>

#include "particles/simulation_state.hpp"

namespace granmix {

Simulation::Impl::SkewPlan Simulation::Impl::skew_plan() const {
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

template <bool Spread>
double Simulation::Impl::row_slope(int len) const {
  const auto at = [&](int t) {
    const Drift& d = skew.row[static_cast<std::size_t>(t)];
    return Spread ? d.spread() : std::sqrt(d.reach);
  };
  const int a = len / 2;
  return (at(len - 1) - at(a)) / (len - 1 - a);
}

void Simulation::Impl::skew_rates(int len) {
  Skew& k = skew;
  const Drift& last = k.row[static_cast<std::size_t>(len) - 1];
  k.reach_now = std::sqrt(last.reach);
  k.spread_now = last.spread();
  if (len >= 8) {
    k.reach_rate = row_slope<false>(len);
    k.spread_rate = row_slope<true>(len);
  }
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

Simulation::Impl::BlockStep Simulation::Impl::try_skew_block(std::int64_t st, std::int64_t left,
                                                             Centre& centre, double& t_mark) {
  if (skew.stale) skew_layout();  // after each list update
  const SkewPlan plan = skew_plan();
  const int len = static_cast<int>(std::min<std::int64_t>(plan.len, left));
  const bool ready = skew.backoff == 0 && touch_recomputable && len >= 2;
  if (!ready || !skew.usable) return {};
  if (plan.refilter) {
    // At the present positions: the steps before st are done (their forces are recomputed by the
    // block's first row).
    step = st;
    rebuild(0, 1, false);
    centre.updated(false);
    skew_layout();
    t_mark = omp_get_wtime();
  }
  if (!skew.usable) return {};  // (the refilter may have left the list unfit for blocks)
  const SkewResult r = skew_block(st, len, centre);
  tm.skewed_s += omp_get_wtime() - t_mark;
  if (r.steps == 0) {
    skew.backoff = r.plain;  // undone: the plain loop for a while
    t_mark = omp_get_wtime();
    return {};
  }
  // The last step counts once its forces are there, as in the plain loop: the next block's first
  // row or the plain loop computes them, and any runaway overlap.
  touch_stale = true;
  if (r.update != kNoUpdate) {
    step = st + r.steps;
    rebuild(0, 1, r.update == kSort);
    if (!error.empty()) return {r.steps, true};
  }
  return {r.steps, false};
}

}  // namespace granmix
