// TeamGather (team_gather.hpp), the fused step's end-of-step hand-over: thread 0 gets every
// thread's value merged in thread order, runs the body once while the others wait, and every
// thread sees what the body wrote; many rounds back to back (the rounds must not mix), teams
// larger than the cores (the waits must yield), a team larger than the slots (the barrier
// path), and an exception in the body leaving the region through run_team.
#include "team_gather.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "team_loop.hpp"

namespace silodem {
namespace {

/// Value of thread t in round r: distinct per thread and round.
long value_of(int t, long r) {
  return 1000 * r + t;
}

/// A merge that depends on the order (a polynomial in the values), so that thread order is
/// checked, not only the set of values.
long ordered_merge(long a, long b) {
  return 31 * a + b;
}

template <class Gather>
void check_rounds(int nt, long rounds, bool ordered) {
  std::vector<long> merged(rounds, -1), seen(static_cast<std::size_t>(nt) * rounds, -1);
  std::vector<int> body_thread(rounds, -1), body_calls(rounds, 0);
  long published = -1;  // written by the body, read by every thread after the hand-over
  omp_set_num_threads(nt);
  run_team(true, [&] {
    const int t = omp_get_thread_num();
    ASSERT_EQ(omp_get_num_threads(), nt);
    for (long r = 0; r < rounds; ++r) {
      const auto merge = [&](long a, long b) { return ordered ? ordered_merge(a, b) : a + b; };
      Gather::run(value_of(t, r), merge, [&](long all) {
        merged[r] = all;
        body_thread[r] = omp_get_thread_num();
        ++body_calls[r];
        published = r;
      });
      seen[static_cast<std::size_t>(t) * rounds + r] = published;
    }
  });
  for (long r = 0; r < rounds; ++r) {
    long want = value_of(0, r);
    for (int t = 1; t < nt; ++t)
      want = ordered ? ordered_merge(want, value_of(t, r)) : want + value_of(t, r);
    ASSERT_EQ(merged[r], want) << "round " << r << ", " << nt << " threads";
    ASSERT_EQ(body_calls[r], 1) << "round " << r;
    ASSERT_EQ(body_thread[r], 0) << "round " << r;
    for (int t = 0; t < nt; ++t)
      ASSERT_EQ(seen[static_cast<std::size_t>(t) * rounds + r], r)
          << "thread " << t << " after round " << r << " of " << nt << " threads";
  }
}

TEST(TeamGather, MergesInThreadOrderAndHandsTheBodysWritesToAll) {
  for (int nt : {1, 2, 3, 7}) check_rounds<TeamGather<long>>(nt, 2000, true);
}

TEST(TeamGather, TeamLargerThanTheSlotsGathersThroughBarriers) {
  // Two slots, five threads: the barrier path (an order-free merge there).
  check_rounds<TeamGather<long, 2>>(5, 300, false);
}

TEST(TeamGather, ErrorInTheBodyLeavesTheRegionOnEveryThread) {
  omp_set_num_threads(3);
  std::vector<int> after(3, 0);
  try {
    run_team(true, [&] {
      for (long r = 0; r < 10; ++r) {
        TeamGather<long>::run(
            1, [](long a, long b) { return a + b; },
            [&](long) {
              if (r == 4) throw std::runtime_error("body failed in round 4");
            });
        ++after[omp_get_thread_num()];
      }
    });
    FAIL() << "the error did not leave the region";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "body failed in round 4");
  }
  // Every thread completed rounds 0 to 3 and none went past the failed one.
  for (int t = 0; t < 3; ++t) EXPECT_EQ(after[t], 4) << "thread " << t;
}

}  // namespace
}  // namespace silodem
