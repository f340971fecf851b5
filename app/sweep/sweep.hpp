// Sweeps: a case with [sweep] runs each point as a child `granmix run --sweep-point` in
// points/<index>/ (one per core), skips points that already finished (resume), runs only its
// shard with --shard i/n, and summarises all finished points into sweep.csv / sweep.json (with
// each result's spread over the points, also in sweep_statistics.csv) and a plot (the paper's
// Fig. 3a phase diagram, or λ against a swept key as in Fig. 3b, c).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/run/runner.hpp"
#include "app/schema/case_spec.hpp"

namespace granmix {

// Loads every point of the sweep (the case with its overrides); throws InputError for the first
// point that is not a valid case.
void validate_sweep_points(const CaseSpec& spec, const std::vector<std::string>& overrides);

// Runs the sweep of `spec` in the prepared report folder. Returns 0 when every point of this
// shard finished, 1 otherwise.
int run_sweep(const CaseSpec& spec, const RunOptions& options, const std::string& folder);

// Writes sweep.csv, sweep.json, sweep_statistics.csv, ensembles.csv (the points that differ only
// in the seed, grouped: sweep_ensemble.hpp) and the plot for the finished points found
// under `folders` (each a sweep folder or a shard of one, all of the same case) into out_dir.
// Returns the finished points found and the sweep's points in all. Throws schema::InputError for
// folders of other cases.
struct SweepCount {
  int finished = 0, total = 0;
};
SweepCount summarise_sweep(const std::vector<std::string>& folders, const std::string& out_dir);

// Whether a sweep folder holds a finished point (points/NNNN/summary.json, as summarise_sweep
// reads them; a folder of gathered tables holds none).
bool has_finished_point(const std::string& folder);

// The DEM work of one sweep point, grains × steps (grains from the area fractions, or counts),
// for scheduling: 0 without a [dem]. Throws schema::InputError as load_case does.
double estimated_point_cost(const CaseSpec& spec, const std::vector<std::string>& overrides,
                            const std::vector<std::string>& point);

struct Report;
// The sweep's figures that exist in `folder` (phase diagram, λ, dispersion, ensemble growth) added
// to `report`, and its headline results from sweep.json set in `results` (the summary's
// results.sweep): the spread over the finished points (n, mean, std, min, max, mean_err) of the
// growth rate, wavelengths, stripe contrast, model parameters and DEM-model differences, and the
// compared mode's growth over each seed ensemble ({seeds, rms_cm, rms_rel, within_2sem}). For a
// finished run and for `granmix analyze`.
void add_sweep_report(const std::string& folder, Report& report, nlohmann::json& results);

// The points a sweep runs at once by default: the cores this process may use (its CPU affinity,
// `cores_seen`), but no more than a Slurm task was given (SLURM_CPUS_PER_TASK, where set to a
// positive number): a site that binds nothing shows every task the whole node.
int points_at_once(int cores_seen, const char* slurm_cpus_per_task);

// Point folder name: points/0007.
std::string point_folder_name(std::size_t index);

}  // namespace granmix
