// Timed runs of the reference workload (no output files; the step loop alone).
#include "particles/dem_bench.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

#include "particles/simulation.hpp"

namespace granmix {

DemParams reference_workload(std::int64_t n_particles) {
  DemParams p;
  p.tray.Lx = 320;
  p.tray.Ly = 16;
  p.tray.A = 1.2;
  p.tray.nu = 12;
  p.contact.kn = 2e5;
  p.contact.restitution = {ContactParams::kDefaultRestitution};
  SpeciesParams b{"b", 1.0, 1.0, 0.0, 0.28, 0.37, 0};
  SpeciesParams s{"s", 0.03, 1.0, 0.0, 0.34, 0.41, 0};
  p.species = {b, s};
  p.dt = 6e-6;
  p.noise_gamma = 0.2;
  p.init = InitialState::segregated;
  if (n_particles > 0) p.tray.Lx = tray_length_for(p, n_particles);
  return p;
}

double tray_length_for(const DemParams& p, std::int64_t n) {
  double per_area = 0;  // disks per cm²
  for (const auto& s : p.species) per_area += s.area_fraction / mean_grain_area(s);
  return per_area > 0 ? std::max(10.0, static_cast<double>(n) / (per_area * p.tray.Ly)) : p.tray.Lx;
}

DemBenchResult bench_dem(const DemParams& p0, std::int64_t steps, int threads, std::int64_t warmup,
                         const Configuration* start) {
  DemParams p = p0;
  p.threads = threads;
  Simulation sim = start ? Simulation(p, *start) : Simulation(p);
  sim.advance(warmup);
  const auto before = sim.timings();
  const auto t0 = std::chrono::steady_clock::now();
  sim.advance(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto after = sim.timings();
  DemBenchResult r;
  r.threads = sim.threads();
  r.team = after.team;
  r.particles = static_cast<std::int64_t>(sim.size());
  r.steps = steps;
  r.wall_s = wall;
  r.particle_steps_per_s = wall > 0 ? static_cast<double>(steps) * r.particles / wall : 0;
  r.neighbour_s = after.neighbour_s - before.neighbour_s;
  r.forces_s = after.forces_s - before.forces_s;
  r.integrate_s = after.integrate_s - before.integrate_s;
  r.skewed_s = after.skewed_s - before.skewed_s;
  r.skewed_blocks = after.skewed_blocks - before.skewed_blocks;
  r.skewed_undone = after.skewed_undone - before.skewed_undone;
  r.rebuilds_per_1000_steps = 1000.0 * static_cast<double>(after.rebuilds - before.rebuilds) / steps;
  r.refilters_per_1000_steps = 1000.0 * static_cast<double>(after.refilters - before.refilters) / steps;
  r.bytes_per_particle = static_cast<double>(sim.memory_bytes()) / r.particles;
  r.contacts_per_particle = static_cast<double>(sim.contacts()) / r.particles;
  const auto lists = sim.list_sizes();
  r.listed_pairs_per_particle = static_cast<double>(lists.pairs) / r.particles;
  r.outer_pairs_per_particle = static_cast<double>(lists.outer_pairs) / r.particles;
  r.grain_share = after.grain_share;
  const std::uint64_t team_ticks = after.team_ticks - before.team_ticks;
  if (team_ticks > 0)
    for (std::size_t u = 0; u < after.busy_ticks.size() && u < static_cast<std::size_t>(r.team); ++u) {
      const std::uint64_t was = u < before.busy_ticks.size() ? before.busy_ticks[u] : 0;
      r.busy_share.push_back(static_cast<double>(after.busy_ticks[u] - was) /
                             static_cast<double>(team_ticks));
    }
  const Configuration cfg = sim.configuration();
  std::uint64_t hsh = 0xcbf29ce484222325ull;
  for (const auto* v : {&cfg.x, &cfg.y, &cfg.vx, &cfg.vy})
    for (double d : *v) {
      std::uint64_t u;
      std::memcpy(&u, &d, 8);
      hsh = (hsh ^ u) * 0x100000001b3ull;
    }
  r.state_hash = hsh;
  return r;
}

}  // namespace granmix
