#pragma once
#include <omp.h>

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
