#pragma once
#include <omp.h>

#include <atomic>
#include <thread>

#include "team_cpus.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace silodem {

/// Sense-reversing spin barrier for the threads of one OpenMP team.
///
/// libgomp's barrier makes futex system calls on every wait here (1.4 us per barrier on the
/// 2-vCPU machine against 0.34 us for a spin); the time step has several barriers per step.
/// When the team has more threads than processors, waiting threads yield at once instead of
/// spinning, so an oversubscribed team (the determinism tests run 7 threads) still advances.
/// One team at a time: the state is shared by every team of the process.
class TeamBarrier {
 public:
  void wait(int team_size) {
    const unsigned gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == team_size - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(gen + 1, std::memory_order_release);
      return;
    }
    spin_until(team_size, [&] { return generation_.load(std::memory_order_acquire) != gen; });
  }

  /// Waits until done() holds: spins, then yields (at once when the team of team_size
  /// threads has more threads than processors, so an oversubscribed team still advances).
  template <class Done>
  static void spin_until(int team_size, Done&& done) {
    // Asked once: omp_get_num_procs asks the kernel for the affinity mask on every call.
    static const int procs = team_cpus();
    const bool oversubscribed = team_size > procs;
    int spins = 0;
    while (!done()) {
      if (!oversubscribed && ++spins < kSpinsBeforeYield)
        pause();
      else
        std::this_thread::yield();
    }
  }

  /// Barriers completed so far (wraps): between two barriers every thread reads the same.
  unsigned generation() const { return generation_.load(std::memory_order_acquire); }

  static TeamBarrier& shared() {
    static TeamBarrier barrier;
    return barrier;
  }

 private:
  // About 100 us of spinning (a pause takes 20 ns here), then yields: a busy machine (tests
  // run two at a time) must not lose whole time slices to a spinning waiter. The waits of the
  // time step at 2 threads are a few to ~20 us; with 10 us of spinning they often ended in
  // sched_yield calls, and the step was about 3 % slower (bench/RESULTS.md).
  static constexpr int kSpinsBeforeYield = 5000;

  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }

  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
};

}  // namespace silodem
