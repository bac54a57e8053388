#pragma once
#include <omp.h>

#include <atomic>
#include <exception>

#include "team_barrier.hpp"
#include "team_loop.hpp"

namespace silodem {

/// Gathers one value of type T from every thread of the team to thread 0, which merges them
/// (merge(a, b), in thread order) and runs body(merged) while the others wait; then all go
/// on. The same as a reduction, a barrier, team_single(body) and its barrier, with fewer
/// cache lines crossing between cores on the way: each thread but 0 publishes its value on
/// its own line and waits on one shared line, which thread 0 writes once body is done. That
/// is one hand-over each way per call instead of four (the vCPUs here are at times 500 ns
/// apart for a round trip, bench/RESULTS.md). If body throws, every thread leaves the team's
/// body together and run_team rethrows the error, as after team_single. A team of more than
/// kSlots threads gathers through the team's barriers instead (merge then in arrival order:
/// it must not depend on the order there, as max and integer sums do not). One team at a
/// time per T, as for TeamBarrier::shared(): the slots are shared by the process.
template <class T, int kSlots = 256>
class TeamGather {
 public:
  template <class Merge, class Body>
  static void run(const T& mine, Merge&& merge, Body&& body) {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    if (nt == 1) {
      body(mine);
      return;
    }
    if (nt > kSlots) {
      // More threads than slots (rare): through the team's barriers.
      const T all = team_reduce_by_barrier(mine, merge);
      team_single([&] { body(all); });
      return;
    }
    // Every thread enters with the same `go` (thread 0 moves it only after all arrived).
    const long round = go_.value.load(std::memory_order_acquire) + 1;
    if (t > 0) {
      slots_[t].value = mine;
      slots_[t].round.store(round, std::memory_order_release);
      TeamBarrier::spin_until(nt,
                              [&] { return go_.value.load(std::memory_order_acquire) == round; });
      if (detail::team_error()) throw detail::TeamAbort{};
      return;
    }
    T all = mine;
    for (int s = 1; s < nt; ++s) {
      std::atomic<long>& r = slots_[s].round;
      TeamBarrier::spin_until(nt, [&] { return r.load(std::memory_order_acquire) == round; });
      all = merge(all, slots_[s].value);
    }
    try {
      body(all);
    } catch (...) {
      detail::team_error() = std::current_exception();
    }
    go_.value.store(round, std::memory_order_release);
    if (detail::team_error()) throw detail::TeamAbort{};
  }

 private:
  struct alignas(64) Slot {
    T value{};
    std::atomic<long> round{0};
  };
  struct alignas(64) Go {
    std::atomic<long> value{0};
  };
  static inline Slot slots_[kSlots];
  static inline Go go_;
};

}  // namespace silodem
