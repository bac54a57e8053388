#pragma once
#include <omp.h>

#include <exception>
#include <utility>

#include "team_barrier.hpp"

namespace silodem {

namespace detail {

/// The first exception thrown inside a team (rethrown by run_team after the region).
inline std::exception_ptr& team_error() {
  static std::exception_ptr error;
  return error;
}

/// Thrown by every thread of a team, at the same point, to leave the region after an error.
struct TeamAbort {};

}  // namespace detail

/// This thread's static share [first, second) of n items (the split never changes results).
inline std::pair<long, long> thread_share(long n) {
  const long t = omp_get_thread_num(), nt = omp_get_num_threads();
  return {n * t / nt, n * (t + 1) / nt};
}

/// A barrier of the team (none in a team of one).
inline void team_barrier() {
  const int nt = omp_get_num_threads();
  if (nt > 1) TeamBarrier::shared().wait(nt);
}

/// Runs body(i) for i in [0, n), each thread its static share, with a closing barrier.
template <class Body>
void team_for_static(long n, Body&& body) {
  // Every thread sees the same n: an empty loop is skipped by all, barrier included.
  if (n == 0) return;
  const auto [lo, hi] = thread_share(n);
  for (long i = lo; i < hi; ++i) body(i);
  team_barrier();
}

/// Runs body on a team of all threads when `parallel`, else on the calling thread alone
/// without any libgomp call. An exception may leave an OpenMP region only this way: it is
/// caught inside and rethrown here, after the region.
template <class Body>
void run_team(bool parallel, Body&& body) {
  if (!parallel) {
    body();
    return;
  }
  detail::team_error() = nullptr;
#pragma omp parallel
  {
    try {
      body();
    } catch (const detail::TeamAbort&) {
      // The error is already recorded.
    } catch (...) {
#pragma omp critical(silodem_team_error)
      if (!detail::team_error()) detail::team_error() = std::current_exception();
    }
  }
  if (std::exception_ptr e = detail::team_error()) {
    detail::team_error() = nullptr;
    std::rethrow_exception(e);
  }
}

/// Runs body on thread 0 of the team, the others waiting at the closing barrier. If body
/// throws, every thread leaves the team's body together and run_team rethrows the error.
template <class Body>
void team_single(Body&& body) {
  if (omp_get_num_threads() == 1) {
    body();
    return;
  }
  if (omp_get_thread_num() == 0) {
    try {
      body();
    } catch (...) {
      detail::team_error() = std::current_exception();
    }
  }
  team_barrier();
  if (detail::team_error()) throw detail::TeamAbort{};
}

/// The merge of every thread's `mine` (merge(a, b) from T{}), the same on every thread, through
/// the team's barriers: for teams too large for the slotted reductions. The merge order is
/// the arrival order, so merge must not depend on it (max, integer sums). One team at a time
/// per T (the partial result is shared by the process).
template <class T, class Merge>
T team_reduce_by_barrier(const T& mine, Merge&& merge) {
  static T shared;
  team_single([] { shared = T{}; });
#pragma omp critical(silodem_team_reduce)
  shared = merge(shared, mine);
  team_barrier();
  const T all = shared;
  team_barrier();  // all have read it before the next call resets it
  return all;
}

}  // namespace silodem
