// How steady are this machine's cores? Every thread runs the same fixed arithmetic for a while,
// without synchronising, and records its speed per 20 ms window; then the threads run the same
// work in rounds of ≈ 7 μs between barriers, as the DEM step loop does. Prints, per thread, the
// fastest, median and slowest window (ns per work unit), the share of its windows within 1.3× of
// the fastest window of any thread, the share where every thread was that fast at once, and the
// share of the barrier rounds spent waiting. On a dedicated machine the windows agree within a few per cent and the
// wait share is a few per cent; on the project's 2-core VMs each vCPU switches between a fast
// and a ≈ 1.7× slower phase every few tens of ms (measured: both fast in ≈ 40 % of the windows),
// so single timings there scatter by that much, and two threads wait for each other at every
// barrier. Usage: vcpu_modes [seconds = 10] [threads = all]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "particles/spin_barrier.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// One work unit: a dependent-free multiply-add sweep over 2048 doubles held in L1 (≈ 1 μs).
double work_unit(std::vector<double>& d) {
  for (double& v : d) v = v * 0.999999 + 1e-9;
  return d[7];
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const int threads = argc > 2 ? std::atoi(argv[2]) : omp_get_max_threads();
  if (!(seconds > 0) || threads < 1) {
    std::fprintf(stderr, "usage: vcpu_modes [seconds > 0] [threads >= 1]\n");
    return 2;
  }
  // Phase 1: free-running windows of 20 ms.
  std::vector<std::vector<double>> window_ns(static_cast<std::size_t>(threads));
  double sink = 0;
#pragma omp parallel num_threads(threads) reduction(+ : sink)
  {
    std::vector<double> d(2048, 1.0);
    std::vector<double>& out = window_ns[static_cast<std::size_t>(omp_get_thread_num())];
    const auto start = Clock::now();
    while (seconds_since(start) < 0.5 * seconds) {
      const auto w0 = Clock::now();
      long units = 0;
      while (seconds_since(w0) < 0.02) {
        for (int k = 0; k < 16; ++k) sink += work_unit(d);
        units += 16;
      }
      out.push_back(1e9 * seconds_since(w0) / static_cast<double>(units));
    }
  }
  std::size_t windows = window_ns[0].size();
  for (const auto& w : window_ns) windows = std::min(windows, w.size());
  // The reference is the fastest window of any thread: what one core of this machine can do.
  double best = 1e300;
  for (const auto& w : window_ns)
    for (std::size_t k = 0; k < windows; ++k) best = std::min(best, w[k]);
  std::printf("free-running, %zu windows of 20 ms per thread (ns per work unit; fastest window of all: %.0f):\n",
              windows, best);
  for (int t = 0; t < threads; ++t) {
    std::vector<double> w(window_ns[static_cast<std::size_t>(t)].begin(),
                          window_ns[static_cast<std::size_t>(t)].begin() + static_cast<std::ptrdiff_t>(windows));
    std::sort(w.begin(), w.end());
    std::size_t fast = 0;
    for (double v : w) fast += v < 1.3 * best;
    std::printf("  thread %d: fastest %.0f, median %.0f, slowest %.0f; within 1.3x of the fastest: %.0f %% of windows\n",
                t, w.front(), w[w.size() / 2], w.back(), 100.0 * static_cast<double>(fast) / static_cast<double>(windows));
  }
  std::size_t all_fast = 0;
  for (std::size_t k = 0; k < windows; ++k) {
    bool fast = true;
    for (int t = 0; t < threads; ++t) fast = fast && window_ns[static_cast<std::size_t>(t)][k] < 1.3 * best;
    all_fast += fast;
  }
  std::printf("  every thread within 1.3x at once: %.0f %% of windows\n",
              100.0 * static_cast<double>(all_fast) / static_cast<double>(windows));
  // Phase 2: the same work in rounds of 20 units (≈ the length of one of the DEM step's two
  // phases for the paper's system on two threads) between barriers, for about the same time.
  constexpr int kUnitsPerRound = 20;
  const long rounds = std::max(1L, static_cast<long>(0.5 * seconds * 1e9 / (kUnitsPerRound * best)));
  granmix::SpinBarrier barrier;
  barrier.reset(threads);
  std::vector<double> busy(static_cast<std::size_t>(threads)), wait(busy);
#pragma omp parallel num_threads(threads) reduction(+ : sink)
  {
    const int t = omp_get_thread_num();
    std::vector<double> d(2048, 1.0);
    double b_s = 0, w_s = 0;
    for (long r = 0; r < rounds; ++r) {
      const auto a = Clock::now();
      for (int k = 0; k < kUnitsPerRound; ++k) sink += work_unit(d);
      const auto b = Clock::now();
      barrier.wait();
      const auto c = Clock::now();
      b_s += std::chrono::duration<double>(b - a).count();
      w_s += std::chrono::duration<double>(c - b).count();
    }
    busy[static_cast<std::size_t>(t)] = b_s;
    wait[static_cast<std::size_t>(t)] = w_s;
  }
  std::printf("%ld rounds of %d work units between barriers (as the DEM step):\n", rounds, kUnitsPerRound);
  for (int t = 0; t < threads; ++t) {
    const double b = busy[static_cast<std::size_t>(t)], w = wait[static_cast<std::size_t>(t)];
    std::printf("  thread %d: waiting %.1f %% of the time\n", t, 100.0 * w / (b + w));
  }
  return sink == 42.0 ? 1 : 0;  // (keeps the work)
}
