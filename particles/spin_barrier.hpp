// A barrier for the DEM step loop's threads. libgomp's `omp barrier` costs ≈ 1.2 μs on the
// project's VMs even for a team of one thread and ≈ 1.5 μs for two (measured: 10⁵ barriers), a
// large share of a 15–30 μs step with two barriers; this one costs ≈ 0.1 μs for two threads and
// nothing for one. Waiters spin with `pause` and yield the core after a while, so an
// oversubscribed machine degrades to scheduler slices rather than burning a core's time slice.
#pragma once
#include <sched.h>

#include <atomic>

namespace granmix {

class SpinBarrier {
 public:
  // Sets the team size; call while no thread waits (e.g. in an `omp single` with its barrier).
  void reset(int threads) {
    threads_ = threads;
    count_.store(0, std::memory_order_relaxed);
  }
  // Returns when all `threads` have called wait(); writes before it are visible after it in every
  // thread (acq_rel on the counter, release/acquire on the phase).
  void wait() {
    wait([] {});
  }
  // The same, and the last thread to arrive runs last() before any thread returns: while every
  // other thread waits, so last() may read what all of them wrote and write what all will read.
  template <class Last>
  void wait(Last&& last) {
    if (threads_ <= 1) {
      last();
      return;
    }
    const unsigned phase = phase_.load(std::memory_order_relaxed);
    if (count_.fetch_add(1, std::memory_order_acq_rel) == threads_ - 1) {
      last();
      count_.store(0, std::memory_order_relaxed);
      phase_.store(phase + 1, std::memory_order_release);
      return;
    }
    for (int spins = 0; phase_.load(std::memory_order_acquire) == phase;) {
      if (++spins < 2000) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        sched_yield();
        spins = 0;
      }
    }
  }

 private:
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<unsigned> phase_{0};
  int threads_ = 1;
};

}  // namespace granmix
