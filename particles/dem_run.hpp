// A whole DEM run with its outputs in the report's dem/ folder: frames.xyz (extended XYZ every
// dump_every), series.csv (t, per species <vx> and kinetic energy per grain, Δv = <vx>_0 − <vx>_1),
// checkpoint.bin (every checkpoint_every, at the end and on request_stop), resumable bit for bit.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

struct DemRunOptions {
  std::string out_dir;  // the dem/ folder; must exist
  bool resume = false;  // continue from out_dir/checkpoint.bin
  std::uint64_t case_hash = 0;
  std::function<void(const Configuration&)> on_snapshot;  // at each requested snapshot time
  std::function<void(double t, double t_end, double steps_per_s)> on_progress;
  // Asked before each stretch of steps: how many threads it may use (0: all of p.threads), so a
  // caller can lend cores to other work (the runner's model) without changing any result. While
  // it limits them, the stretches are short (≤ 2000 steps) so the cores come back soon.
  std::function<int()> threads_now;
  // Use no more threads than help (TeamChooser; stretches of ≤ 2000 steps, so a slow team is left
  // soon): for cores lent by a sweep, which other work on the machine may hold. Off: the threads
  // threads_now allows.
  bool choose_team = false;
};

struct DemRunResult {
  std::int64_t steps = 0;        // steps taken in this call
  std::int64_t total_steps = 0;  // the run's steps from t = 0 (a resumed run's earlier ones too)
  double wall_s = 0;
  bool interrupted = false;
  std::size_t particles = 0;
  double particle_steps_per_s = 0;
  double final_time = 0;       // s
  double final_delta_v = 0;    // cm/s
  std::int64_t rebuilds = 0;   // cell rebuilds (and outer list) in this call
  std::int64_t refilters = 0;  // list updates from the outer list in this call
  double lent_s = 0;           // wall seconds run on fewer threads than p.threads (threads_now)
  std::string kernels;         // Simulation::kernels() of this call (a resumed run: this machine's)
  int threads_max = 0;         // the most threads an advance call of this call ran on
};

DemRunResult run_dem(const DemParams& p, const DemRunOptions& opt);

// Async-signal-safe: the running run_dem writes a checkpoint and returns with interrupted = true.
void request_stop();
// Clears a pending stop request (run_dem does this when it starts).
void clear_stop_request();

}  // namespace granmix
