#pragma once
#include <omp.h>

#include <utility>

#include "team_barrier.hpp"

namespace silodem {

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
/// without any libgomp call.
template <class Body>
void run_team(bool parallel, Body&& body) {
  if (!parallel) {
    body();
    return;
  }
#pragma omp parallel
  body();
}

/// Runs body on thread 0 of the team, the others waiting at the closing barrier.
template <class Body>
void team_single(Body&& body) {
  if (omp_get_thread_num() == 0) body();
  team_barrier();
}

}  // namespace silodem
