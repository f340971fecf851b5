// `granmix bench`: median of `repeats` timed runs of particles/dem_bench.hpp per thread count.
#include "app/cli/bench_dem.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/schema/case_spec.hpp"
#include "app/schema/schema.hpp"
#include "particles/dem_bench.hpp"
#include "particles/frames_io.hpp"

namespace granmix {

namespace {
// The reference workload, or a case's DEM parameters; with --state, that configuration as the
// start (read once here, so a bad file is reported before any timing).
struct Workload {
  DemParams params;
  std::optional<Configuration> start;
};

Workload bench_workload(const BenchOptions& opt) {
  if (opt.particles > 0 && !opt.state_file.empty())
    throw schema::InputError(
        "bench: --particles and --state exclude each other (the state fixes the grains)");
  Workload w;
  DemParams& p = w.params;
  if (opt.case_file.empty()) {
    p = reference_workload(opt.particles);
  } else {
    const CaseSpec spec = load_case(opt.case_file, {}, true);
    if (!spec.dem)
      throw schema::InputError(opt.case_file + ": bench needs a [dem] section (the DEM's parameters)");
    p = *spec.dem;
    if (opt.particles > 0) {  // a longer (or shorter) tray at the case's density
      for (const auto& s : p.species)
        if (s.count > 0)
          throw schema::InputError(opt.case_file +
                                   ": --particles needs every species given by area_fraction (species " +
                                   s.name + " has a count)");
      p.tray.Lx = tray_length_for(p, opt.particles);
    }
  }
  apply_environment(p.execution, [](const char* name) -> const char* { return std::getenv(name); });
  if (!opt.state_file.empty()) {
    const std::string what = "bench --state " + opt.state_file + ": ";
    Configuration c;
    try {
      c = read_configuration_file(opt.state_file);
    } catch (const std::exception& e) {
      throw schema::InputError(what + e.what());
    }
    if (c.size() == 0) throw schema::InputError(what + "no grains");
    if ((c.Lx > 0 && c.Lx != p.tray.Lx) || (c.Ly > 0 && c.Ly != p.tray.Ly))
      throw schema::InputError(what + "tray " + std::to_string(c.Lx) + " x " + std::to_string(c.Ly) +
                               " cm differs from the workload's " + std::to_string(p.tray.Lx) + " x " +
                               std::to_string(p.tray.Ly) +
                               " cm (give the case it was written by with --case)");
    // Unknown species, grains outside the walls, …: refused by the Simulation (below, exit 2).
    c.Lx = p.tray.Lx;
    c.Ly = p.tray.Ly;
    w.start = std::move(c);
  }
  return w;
}

// One thread count's entry of --json: the median run `m` of `runs` (sorted by speed).
nlohmann::json bench_json(const DemBenchResult& m, const std::vector<DemBenchResult>& runs) {
  return {{"threads", m.threads},
          {"threads_run", m.team},
          {"particles", m.particles},
          {"steps", m.steps},
          {"runs", runs.size()},
          // (keys print sorted: the plain key, the median, comes first for readers
          // that take the first *particle_steps_per_s* key, e.g. bench/lammps)
          {"particle_steps_per_s", m.particle_steps_per_s},
          {"particle_steps_per_s_median", m.particle_steps_per_s},
          {"particle_steps_per_s_min", runs.front().particle_steps_per_s},
          {"particle_steps_per_s_max", runs.back().particle_steps_per_s},
          {"ns_per_particle_step", 1e9 / m.particle_steps_per_s},
          {"time_split_s",
           {{"neighbour", m.neighbour_s},
            {"forces", m.forces_s},
            {"integrate", m.integrate_s},
            {"skewed", m.skewed_s},
            {"output", 0.0}}},
          {"skewed_blocks", m.skewed_blocks},
          {"skewed_blocks_undone", m.skewed_undone},
          {"rebuilds_per_1000_steps", m.rebuilds_per_1000_steps},
          {"refilters_per_1000_steps", m.refilters_per_1000_steps},
          {"bytes_per_particle", m.bytes_per_particle},
          {"contacts_per_particle", m.contacts_per_particle},
          {"grain_share_per_thread", m.grain_share}};
}

// One thread count's lines of the text report: the median run `m` of `runs` (sorted by speed).
void print_bench_text(const DemBenchResult& m, const std::vector<DemBenchResult>& runs) {
  const double total = m.neighbour_s + m.forces_s + m.integrate_s + m.skewed_s;
  std::printf(
      "threads %d: %.3e particle-steps/s (median of %zu; min %.3e, max %.3e), %.2f ns per "
      "particle-step\n",
      m.threads, m.particle_steps_per_s, runs.size(), runs.front().particle_steps_per_s,
      runs.back().particle_steps_per_s, 1e9 / m.particle_steps_per_s);
  if (m.team != m.threads)  // a large tray: one thread in time-skewed blocks beats two in the plain loop
    std::printf("  ran on %d thread (time-skewed blocks; GRANMIX_SKEW=off keeps %d)\n", m.team, m.threads);
  std::printf(
      "  N = %lld, %lld steps; split: neighbour %.1f %%, contact forces %.1f %%, "
      "drive/drag/noise/integration %.1f %%, output 0 %%\n",
      static_cast<long long>(m.particles), static_cast<long long>(m.steps), 100 * m.neighbour_s / total,
      100 * m.forces_s / total, 100 * m.integrate_s / total);
  if (m.skewed_blocks > 0)  // one thread on a large tray: forces and integration not separable
    std::printf(
        "  time-skewed blocks (forces and integration of several steps per pass): %.1f %% of the time, "
        "%lld blocks, %lld undone (a list update inside)\n",
        100 * m.skewed_s / total, static_cast<long long>(m.skewed_blocks),
        static_cast<long long>(m.skewed_undone));
  std::printf(
      "  neighbour rebuilds per 1000 steps: %.1f (cells and outer list) + %.1f (list from the outer "
      "list); memory: %.0f bytes per particle; %.3f contacts per particle at the end\n",
      m.rebuilds_per_1000_steps, m.refilters_per_1000_steps, m.bytes_per_particle, m.contacts_per_particle);
  if (m.grain_share.size() > 1) {  // the load balance's split: unequal when a core is slower
    std::printf("  grains per thread (load balance):");
    for (std::size_t u = 0; u < m.grain_share.size(); ++u)
      std::printf("%s %.1f %%", u ? " /" : "", 100 * m.grain_share[u]);
    std::printf("\n");
  }
}
}  // namespace

int run_bench_command(const BenchOptions& opt) {
  std::vector<int> counts = opt.threads > 0 ? std::vector<int>{opt.threads} : std::vector<int>{1, 2};
  const Workload w = bench_workload(opt);
  const DemParams& p = w.params;
  nlohmann::json out = nlohmann::json::array();
  for (int t : counts) {
    std::vector<DemBenchResult> runs;
    for (int r = 0; r < std::max(1, opt.repeats); ++r) {
      try {
        runs.push_back(bench_dem(p, opt.steps, t, 2000, w.start ? &*w.start : nullptr));
      } catch (const std::invalid_argument& e) {  // parameters or state the step loop refuses
        throw schema::InputError(std::string("bench") +
                                 (opt.state_file.empty() ? "" : " --state " + opt.state_file) + ": " +
                                 e.what());
      }
    }
    std::sort(runs.begin(), runs.end(),
              [](const auto& a, const auto& b) { return a.particle_steps_per_s < b.particle_steps_per_s; });
    const DemBenchResult& m = runs[runs.size() / 2];
    if (opt.json)
      out.push_back(bench_json(m, runs));
    else
      print_bench_text(m, runs);
  }
  if (opt.json) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace granmix
