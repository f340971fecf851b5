// One core's memory bandwidth, the floor under the DEM's cost per particle-step once its arrays
// outgrow the caches (bench/scaling.sh at N = 5·10⁵ and 2·10⁶): a read-only sweep (a dot product
// of two arrays) and a triad c = a + s·b, over arrays far larger than the last-level cache.
// Prints GB/s per sweep; the triad counts the 24 bytes a grain's element moves (two reads, one
// write), not the write-allocate read. Usage: bandwidth [MiB per array = 256] [rounds = 3]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  const std::size_t mib = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 256;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 3;
  if (mib == 0 || rounds <= 0) {
    std::fprintf(stderr, "usage: bandwidth [MiB per array > 0] [rounds > 0]\n");
    return 2;
  }
  const std::size_t n = mib * (1u << 20) / sizeof(double);  // a multiple of 8
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 0.0);  // touched once: no page faults timed
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (int r = 0; r < rounds; ++r) {
    auto t0 = Clock::now();
    // Eight partial sums: one running sum would be bound by the add's latency, not by memory.
    double part[8] = {};
    for (std::size_t i = 0; i + 8 <= n; i += 8)
      for (int l = 0; l < 8; ++l) part[l] += a[i + l] * b[i + l];
    double dot = 0;
    for (double p : part) dot += p;
    const double read_s = seconds(t0);
    t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) c[i] = a[i] + 1.5 * b[i];
    const double triad_s = seconds(t0);
    // dot and c are printed so that the compiler keeps both sweeps.
    std::printf("round %d: read %.1f GB/s, triad %.1f GB/s (check %.0f %.1f)\n", r + 1,
                16.0 * n / read_s / 1e9, 24.0 * n / triad_s / 1e9, dot, c[n / 2]);
  }
  return 0;
}
