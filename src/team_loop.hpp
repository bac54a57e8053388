#pragma once
#include <omp.h>

#include <utility>

namespace silodem {

/// Runs body(i) for i in [0, n), shared among the threads of the current team with a closing
/// barrier (static schedule), or as a plain loop in a team of one: libgomp's loop and barrier
/// calls cost system calls even there.
template <class Body>
void team_for_static(long n, Body&& body) {
  // Every thread sees the same n: an empty loop is skipped by all, barrier included.
  if (n == 0) return;
  if (omp_get_num_threads() == 1) {
    for (long i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp for schedule(static)
  for (long i = 0; i < n; ++i) body(i);
}

/// The same with a dynamic schedule, one iteration at a time (uneven work per iteration).
template <class Body>
void team_for_dynamic(long n, Body&& body) {
  if (n == 0) return;
  if (omp_get_num_threads() == 1) {
    for (long i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp for schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) body(i);
}

/// This thread's static share [first, second) of n items (the split never changes results).
inline std::pair<long, long> thread_share(long n) {
  const long t = omp_get_thread_num(), nt = omp_get_num_threads();
  return {n * t / nt, n * (t + 1) / nt};
}

/// A barrier of the team (none in a team of one, where libgomp's would cost system calls).
inline void team_barrier() {
  if (omp_get_num_threads() > 1) {
#pragma omp barrier
  }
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

/// Runs body on one thread of the team, the others waiting at the closing barrier.
template <class Body>
void team_single(Body&& body) {
  if (omp_get_num_threads() == 1) {
    body();
    return;
  }
#pragma omp single
  body();
}

}  // namespace silodem
