// The DEM of the paper: disks with linear spring-dashpot contacts f = kn δ n − γ_n m_red v_n, tray
// drag −μ(v − v_tray), tilt m g sinθ x̂ and white noise ⟨ξξ⟩ = 2Γδ, integrated with a symmetric
// splitting (half kick, half drift, exact Ornstein–Uhlenbeck step, half drift, half kick) or leapfrog.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// NaN/Inf in the state or a runaway overlap (δ > D_min/2): the message names the step, time,
// particle and the likely cause (dt too large or kn too stiff).
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A checkpoint with a bad magic, version, checksum, or one written for another case.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  // Builds the initial state from p.init (segregated, mixed or file). Throws std::invalid_argument
  // for parameters the step loop cannot run (dt > t_c,min/10, tray shorter than three cells).
  explicit Simulation(const DemParams& p);
  // Starts from a given configuration (species matched by name to p.species; masses from the
  // configuration when present, else from the species).
  Simulation(const DemParams& p, const Configuration& initial);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void advance(std::int64_t steps);
  double time() const;  // s
  std::int64_t step() const;
  double dt() const;  // s
  std::size_t size() const;
  // Snapshot in particle-id order, positions wrapped into [0, Lx), velocities at the step time.
  Configuration configuration() const;

  struct SpeciesStats {
    std::vector<double> mean_vx;                   // cm/s, per species
    std::vector<double> mean_vy;                   // cm/s
    std::vector<double> kinetic_energy_per_grain;  // erg
    double delta_v = 0;  // cm/s, <vx>_species0 − <vx>_species1 (0 with one species)
  };
  SpeciesStats stats() const;
  // Kinetic (erg) and elastic contact energy ½ kn Σ δ² (erg).
  double kinetic_energy() const;
  double elastic_energy() const;
  // Touching pairs (δ > 0) at the present positions: the contact loop's work, which decides how
  // the cost per step compares between states (the initial state's overlaps relax over ≈ 10³ steps).
  std::size_t contacts() const;
  // Pairs in the list the forces read (each one's distance is tested every step) and in the outer
  // list the refilters read, over all threads' parts, at the last list update.
  struct ListSizes {
    std::size_t pairs = 0, outer_pairs = 0;
  };
  ListSizes list_sizes() const;
  double momentum_x() const;  // g cm/s

  void save_checkpoint(std::ostream& out, std::uint64_t case_hash) const;
  void load_checkpoint(std::istream& in, std::uint64_t case_hash);

  struct Timings {
    double neighbour_s = 0, forces_s = 0, integrate_s = 0;
    // Time-skewed blocks (one thread, large trays): forces and integration of several steps per
    // pass over the tray, not separable.
    double skewed_s = 0;
    std::int64_t skewed_blocks = 0;  // blocks run (an undone block's rerun counts again)
    std::int64_t skewed_undone = 0;  // blocks undone (a rebuild inside, or a check failed)
    std::int64_t rebuilds = 0;       // cell rebuilds (sort, outer list, list)
    std::int64_t refilters = 0;      // list updates filtered from the outer list without a cell rebuild
    // Share of the grains each thread handles now (set by the load balance at each rebuild;
    // equal shares before the first rebuild on a team).
    std::vector<double> grain_share;
    // Threads the last advance call ran on: threads(), or fewer under limit_threads, or one where
    // two would run a large tray (≥ 5·10⁵ grains) slower than one thread in time-skewed blocks.
    int team = 1;
    // The threads' balance, in TSC ticks counted on teams of two threads or more (zero on one):
    // per thread the time it worked in the step loop (kicks, integration, its share of the list
    // updates and of the forces; barrier waits left out), and the time the advance calls' teams
    // ran. busy_ticks[t] / team_ticks is thread t's busy share; one minus it, its waits.
    std::vector<std::uint64_t> busy_ticks;
    std::uint64_t team_ticks = 0;
  };
  Timings timings() const;
  // The load balance gives each thread a share of the grains in proportion to its measured speed.
  // With relative speeds given here (one per thread, > 0) it uses them instead; empty: measure
  // again. For tests (any split gives the same trajectory) and for studies of the balance.
  void set_thread_speeds(std::vector<double> speeds);
  std::size_t memory_bytes() const;
  int threads() const;
  // The kernels in use: the distance test ("avx512", "avx2", "portable") and the contact law
  // ("avx512" or "generic"), e.g. "avx512/avx512". They give the same results; for tests and reports.
  std::string kernels() const;
  // The following advance calls run on at most n of threads() (0: all of them), e.g. to lend a core
  // to other work for a while. The trajectory does not depend on the team size, so this changes
  // no result.
  void limit_threads(int n);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace granmix
