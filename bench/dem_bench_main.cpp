// dem_bench [particles] [steps] [threads] [uniform|gaussian|none] [warmup steps]: times the reference
// workload (see particles/dem_bench.hpp) and prints one line per run. Used for the numbers in
// bench/README.md. GRANMIX_OUTER_SKIN sets the outer list's skin (largest diameters; unset: "auto");
// GRANMIX_PAIR_KERNEL, GRANMIX_SKEW, GRANMIX_SKEW_SHAPE and GRANMIX_EXTRA_REFILTERS the execution
// options (particles/execution_options.hpp).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "particles/dem_bench.hpp"

int main(int argc, char** argv) {
  try {
    const long long n = argc > 1 ? std::atoll(argv[1]) : 0;
    const long long steps = argc > 2 ? std::atoll(argv[2]) : 20000;
    const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
    auto p = granmix::reference_workload(n);
    if (argc > 4) {  // uniform | gaussian | none
      const std::string noise = argv[4];
      if (noise == "none")
        p.noise_gamma = 0;
      else
        p.noise = granmix::parse_word(granmix::kNoiseDistributionWords, noise, "noise");
    }
    if (const char* outer = std::getenv("GRANMIX_OUTER_SKIN")) p.outer_skin = std::atof(outer);
    granmix::apply_environment(p.execution,
                               [](const char* name) -> const char* { return std::getenv(name); });
    const long long warmup = argc > 5 ? std::atoll(argv[5]) : 2000;
    const auto r = granmix::bench_dem(p, steps, threads, warmup);
    std::printf(
        "N=%lld steps=%lld threads=%d%s  %.3e particle-steps/s  (%.1f ns/particle-step)  "
        "split: neighbour %.3f s, forces %.3f s, integrate %.3f s, skewed blocks %.3f s (%lld, %lld undone)  "
        "rebuilds/1000 steps %.1f  refilters/1000 steps %.1f  bytes/particle %.0f  contacts/particle %.3f  "
        "state %016llx\n",
        (long long)r.particles, (long long)r.steps, r.threads,
        r.team != r.threads ? " (ran on 1: time-skewed blocks)" : "", r.particle_steps_per_s,
        1e9 / r.particle_steps_per_s, r.neighbour_s, r.forces_s, r.integrate_s, r.skewed_s,
        (long long)r.skewed_blocks, (long long)r.skewed_undone, r.rebuilds_per_1000_steps,
        r.refilters_per_1000_steps, r.bytes_per_particle, r.contacts_per_particle,
        (unsigned long long)r.state_hash);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_bench: %s\n", e.what());
    return 1;
  }
}
