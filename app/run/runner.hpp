// The case runner: runs the modules a case asks for, in order DEM → analysis → model → compare,
// into one report folder, then writes report.md and summary.json (last). Sweeps run their points
// as child processes of this program, one per core, each in points/<index>/.
#pragma once
#include <string>
#include <vector>

#include "app/schema/case_spec.hpp"

namespace granmix {

struct RunOptions {
  std::string out_dir;                 // -o
  std::vector<std::string> overrides;  // --set, as given (passed on to sweep points)
  int threads = 0;                     // --threads; 0 = default
  bool resume = false, force = false, quiet = false;
  bool sweep_point = false;  // this process runs one point of a sweep
  // --thread-share FILE (sweep points): the DEM runs on as many of its --threads as FILE says at
  // the time (app/run/thread_share.hpp), and the model after the DEM, not beside it.
  std::string thread_share;
  std::string shard;         // --shard i/n
  std::string self_exe;      // path of this program, for sweep children
};

// Returns the exit code (0 ok, 1 a run failed). Throws schema::InputError for bad input.
int run_case(const CaseSpec& spec, const RunOptions& options);

// Merges sweep folders (whole sweeps or shards) into one sweep summary in out_dir.
int gather_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet);

}  // namespace granmix
