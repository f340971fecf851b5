// The cores a sweep point may use right now. A sweep starts each point with one core's share
// and, once no point is left to start, hands the cores that finished points free to those still
// running (a 3-seed sweep on 2 cores otherwise runs its last seed alone on one core). The sweep
// writes each point's share to a small file (points/NNNN.threads: one whole number); the point's
// DEM reads it between its advance calls (particles/dem_run: DemRunOptions::threads_now). The
// trajectory does not depend on the thread count, so a share changes no result.
#pragma once
#include <string>
#include <vector>

namespace granmix {

// Writes `threads` (≥ 1) to `path` atomically (a reader never sees a partial number).
void write_thread_share(const std::string& path, int threads);

// The share in `path`, clamped to [1, max_threads]; 1 when the file is missing or unreadable
// (a point's first share is one core).
int read_thread_share(const std::string& path, int max_threads);

// The cores `cores` split among `running` points as evenly as whole numbers allow (the first
// cores % running get one more); every point gets at least one.
std::vector<int> split_cores(int cores, int running);

}  // namespace granmix
