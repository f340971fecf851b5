// The time-skewed blocks' layout (see Skew in simulation_state.hpp): when they run, the slabs of
// cell columns and their pair ranges, the check of the outer list the blocks rely on, the scratch
// and carry areas of the touching pairs, and the lookup of a slab's pairs there.
#include <algorithm>

#include "particles/simulation_state.hpp"

namespace granmix {

// Auto: from 5·10⁴ grains. Below, one thread's arrays sit in the last-level cache and the plain
// loop is as fast or faster (10⁸ particle-steps per s, plain against skewed, three alternated
// runs each: 3.68–3.74 / 3.76–3.78 at 5·10⁴, 3.64–3.74 / 3.83–3.86 at 7·10⁴; at 2·10⁴ the tray
// is shorter than a first tile of the default shape).
bool Simulation::Impl::skew_wanted() const {
  return skew.mode == SkewMode::on || (skew.mode == SkewMode::automatic && n >= 50000);
}

// Two threads: from 5·10⁵ grains one thread in time-skewed blocks is faster than two in the plain
// loop, which then waits on memory (a 2-core VM, 10⁸ particle-steps per s, two plain threads
// against one skewed, two alternated runs: 4.49–4.53 / 3.64–3.67 at 3·10⁵, 3.94–3.99 / 3.60–3.63
// at 4·10⁵, 3.52–3.60 / 3.69–3.73 at 5·10⁵; ns per particle-step, 3.2 / 2.9 at 10⁶, 4.8 / 3.0 at
// 2·10⁶). SkewMode::on takes one thread at any size, off keeps the two.
bool Simulation::Impl::skew_instead_of_two() const {
  return skew.mode == SkewMode::on || (skew.mode == SkewMode::automatic && n >= 500000);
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
    k.outer_fits = skew_outer_fits();
  }
  if (!k.outer_fits) return;
  skew_size_areas();
  k.usable = true;
}

bool Simulation::Impl::skew_outer_fits() const {
  const Skew& k = skew;
  const std::size_t ns_ = static_cast<std::size_t>(k.nslab);
  const PairList& outer = nl.outer_part(0);
  std::size_t sl = 0;
  for (std::size_t q = 0; q < outer.n; ++q) {
    const std::int32_t i = outer.i[q], j = outer.j[q];
    while (sl < ns_ && i >= k.first[sl + 1]) ++sl;
    if (sl >= ns_ || i < k.first[sl]) return false;
    const bool own = j >= k.first[sl] && j < k.first[sl + 1];
    const bool next = sl + 1 < ns_ ? j >= k.first[sl + 1] && j < k.first[sl + 2] : j >= 0 && j < k.first[1];
    if (!own && !(next && i >= k.edge[sl])) return false;
    if (sl + 1 < ns_ && outer.shift[q] != 0.0) return false;
  }
  return true;
}

void Simulation::Impl::skew_size_areas() {
  Skew& k = skew;
  const int L = k.steps, W = k.width;
  const std::size_t ns_ = static_cast<std::size_t>(k.nslab);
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

}  // namespace granmix
