// The neighbour-list update policy: after each step's integration the drifts of the grains
// (Drift, Centre in simulation_state.hpp) decide whether the list the forces read is refiltered
// from the outer list or the grains are re-sorted by cell and both lists rebuilt (update_due),
// and rebuild does either, split over the step loop's threads.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "particles/simulation_state.hpp"

namespace granmix {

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
  const double lx = Lx, ly = Ly;
  double finite = 0;   // 0 · v is 0 for finite v, NaN otherwise
  double outside = 0;  // 1 once a grain is beyond a wall (only a grain that crossed the tray in a step)
#pragma omp simd reduction(+ : finite) reduction(max : outside)
  for (std::size_t i = a; i < e; ++i) {
    finite += 0.0 * X[i] + 0.0 * Y[i] + 0.0 * VX[i] + 0.0 * VY[i];
    outside = std::max(outside, Y[i] >= 0.0 && Y[i] <= ly ? 0.0 : 1.0);
    double xi = X[i] - lx * std::floor(X[i] / lx);
    xi = xi >= lx ? xi - lx : xi;
    X[i] = xi;
  }
  return finite == 0 && outside == 0;
}

// Thread t of T (all T call it; T = 1 outside the step loop's region). Each thread checks and
// wraps its own particle range and assigns its grains' cells, one thread counting-sorts by cell,
// the threads gather the grains of their own destination range into the new order and build the
// pair list for their own cell columns; each keeps its part (forces tests it in place). The parts
// in order and the new order are those of a serial rebuild for any T. Working by range keeps each
// thread's share of the arrays and of the list in its own cache; thread 0 merging the parts made
// thread 1's next pair search 3× slower (measured, sheared state at dt = "auto", 2 threads).
void Simulation::Impl::rebuild(int t, int T, bool sort) {
  if (t == 0) note_list_update(sort);
  if (!sort) return refilter(t, T);
  if (!wrap_and_assign_cells(t, T)) return;
  const std::uint64_t work0 = busy_clock(T);
  const auto range = particle_range(t, T);  // the new split
  gather_range(range.first, range.second);
  permute_grain_properties(range.first, range.second, T);
  sync_then(T, [&] {
    x.swap(x_gathered);
    y.swap(y_gathered);
    vx.swap(vx_gathered);
    vy.swap(vy_gathered);
    id.swap(id_gathered);
    sp.swap(sp_gathered);
  });
  species_properties(range.first, range.second);
  interleave_positions(range.first, range.second);
  sync_then(T, [] {});
  nl.build_part(t, column_split[static_cast<std::size_t>(t)], column_split[static_cast<std::size_t>(t) + 1],
                x.data(), y.data(), r.data(), refilter_xy());  // x, y (and xy) were just put in cell order
  busy[static_cast<std::size_t>(t)].ticks += busy_clock(T) - work0;
  // Each thread keeps its part: merging meant pulling part t into thread 0's cache.
  sync_then(T, [&] {
    ensure_touch_capacity();
    ++tm.rebuilds;
    tm.neighbour_s += omp_get_wtime() - rebuild_started;
  });
}

void Simulation::Impl::note_list_update(bool sort) {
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

void Simulation::Impl::refilter(int t, int T) {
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
  sync_then(T, [&] {
    ensure_touch_capacity();
    ++tm.refilters;
    tm.neighbour_s += omp_get_wtime() - rebuild_started;
  });
}

bool Simulation::Impl::wrap_and_assign_cells(int t, int T) {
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
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(vx[i]) || !std::isfinite(vy[i]) ||
            !(y[i] >= 0.0 && y[i] <= Ly))
          bad = static_cast<std::int64_t>(i);
    }
    not_finite[static_cast<std::size_t>(t)] = bad;
  }
  // The serial part, by the last thread to arrive while the others wait.
  sync_then(T, [&] { sort_and_split(T); });
  return error.empty();
}

void Simulation::Impl::sort_and_split(int T) {
  for (int u = 0; u < T && error.empty(); ++u) {  // the first such grain in particle order
    const std::int64_t k = not_finite[static_cast<std::size_t>(u)];
    if (k < 0) continue;
    const std::size_t i = static_cast<std::size_t>(k);
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(vx[i]) && std::isfinite(vy[i])) {
      std::ostringstream what;  // finite but beyond a wall: it crossed the whole tray in one step
      what << "y = " << y[i] << " cm is outside the walls (0, Ly = " << Ly << " cm) at |v| = "
           << std::hypot(vx[i], vy[i]) << " cm/s (noise or initial velocities far too large?)";
      error = describe(static_cast<std::int32_t>(k), what.str());
    } else {
      error = describe(static_cast<std::int32_t>(k), "position or velocity is not finite");
    }
  }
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
}

void Simulation::Impl::gather_range(std::size_t a, std::size_t e) {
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
}

void Simulation::Impl::permute_grain_properties(std::size_t a, std::size_t e, int T) {
  const std::int32_t* const ord = order.data();
  // Grain by grain properties that are not their species' (polydispersity, masses ∝ D² or from a
  // file): array by array through the shared scratch (gather this range, wait until every thread
  // has read the array, copy the range back; the next array's gather writes only this range).
  const auto permute = [&](GrainArray<double>& v) {
    for (std::size_t q = a; q < e; ++q) scratch_d[q] = v[ord[q]];
    sync_then(T, [] {});
    for (std::size_t q = a; q < e; ++q) v[q] = scratch_d[q];
  };
  if (!species_radii) permute(r);
  if (!species_masses)
    for (GrainArray<double>* v : {&m, &inv_m, &decay, &tilt_kick, &noise_kick}) permute(*v);
}

void Simulation::Impl::species_properties(std::size_t a, std::size_t e) {
  if (species_radii)
    for (std::size_t q = a; q < e; ++q) r[q] = per_species[static_cast<std::size_t>(sp[q])].radius;
  if (species_masses) {
    for (std::size_t q = a; q < e; ++q) {
      const SpeciesConstants& k = per_species[static_cast<std::size_t>(sp[q])];
      m[q] = k.mass;
      inv_m[q] = k.inv_m;
      decay[q] = k.decay;
      tilt_kick[q] = k.tilt_kick;
      noise_kick[q] = k.noise_kick;
    }
  }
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

}  // namespace granmix
