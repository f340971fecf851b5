#include "app/run/thread_share.hpp"

#include <algorithm>
#include <fstream>

#include "common/atomic_file.hpp"

namespace granmix {

void write_thread_share(const std::string& path, int threads) {
  write_file_atomic(path, std::to_string(std::max(1, threads)) + "\n");
}

int read_thread_share(const std::string& path, int max_threads) {
  std::ifstream in(path);
  long n = 0;
  if (!(in >> n)) return 1;
  return static_cast<int>(std::clamp<long>(n, 1, std::max(1, max_threads)));
}

std::vector<int> split_cores(int cores, int running) {
  if (running <= 0) return {};
  std::vector<int> share(static_cast<std::size_t>(running), std::max(1, cores / running));
  if (cores > running)
    for (int k = 0; k < cores % running; ++k) ++share[static_cast<std::size_t>(k)];
  return share;
}

}  // namespace granmix
