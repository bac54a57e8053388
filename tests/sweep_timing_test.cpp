// The sweep statistics the reference benchmark prints: means, deviations and the spread
// between threads, against values worked out by hand; and the balance feeding them only with
// steps in which every thread swept.
#include "sweep_timing.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "thread_balance.hpp"

namespace silodem {
namespace {

// The inputs are multiples of 1/4, so thread 0's sums, means and squares and the spreads are
// exact in double (EXPECT_EQ); thread 1's mean divides by 3 and rounds, and what is built on
// it rounds a few times more: within DOUBLE_EQ's 4 ulps.
TEST(SweepTiming, MeansDeviationsAndSpread) {
  SweepTiming st;
  st.add_step(std::vector<double>{1.0, 1.5});
  st.add_step(std::vector<double>{2.0, 1.25});
  st.add_step(std::vector<double>{3.0, 1.25});
  ASSERT_EQ(st.steps(), 3);
  ASSERT_EQ(st.threads(), 2);
  EXPECT_EQ(st.mean(0), 2.0);
  // Thread 1: mean 4/3 is not exact; its deviation is sqrt((1/36 + 1/144 * 2) / 2).
  EXPECT_DOUBLE_EQ(st.mean(1), 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(st.sd(0), 1.0);
  EXPECT_DOUBLE_EQ(st.sd(1), std::sqrt((1.0 / 36.0 + 2.0 / 144.0) / 2.0));
  // Spreads 0.5, 0.75, 1.75; longest 1.5, 2, 3.
  EXPECT_EQ(st.mean_spread(), 1.0);
  EXPECT_DOUBLE_EQ(st.mean_longest(), 6.5 / 3.0);
}

TEST(SweepTiming, StepsWithoutEveryThreadsTimeAreLeftOut) {
  SweepTiming st;
  st.add_step(std::vector<double>{1.0, 0.0});
  st.add_step(std::vector<double>{});
  EXPECT_EQ(st.steps(), 0);
  EXPECT_EQ(st.mean_spread(), 0.0);
  st.add_step(std::vector<double>{1.0, 2.0});
  EXPECT_EQ(st.steps(), 1);
  EXPECT_EQ(st.sd(0), 0.0);
  // A team of another size starts afresh.
  st.add_step(std::vector<double>{1.0, 2.0, 4.0});
  EXPECT_EQ(st.steps(), 1);
  EXPECT_EQ(st.threads(), 3);
  EXPECT_EQ(st.mean_spread(), 3.0);
}

TEST(ThreadBalance, TimesOnlyStepsInWhichEveryThreadSwept) {
  ThreadBalance balance;
  balance.shares(2);
  balance.record(0, 100, 1.0);
  balance.record(1, 100, 2.0);
  balance.update();
  // A step in which thread 1 had no blocks: no spread to report.
  balance.record(0, 100, 1.0);
  balance.record(1, 0, 5.0);
  balance.update();
  EXPECT_EQ(balance.timing().steps(), 1);
  EXPECT_EQ(balance.timing().mean_spread(), 1.0);
  // The last counted step is the first one, with the even shares it ran on.
  EXPECT_EQ(balance.last_seconds(), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(balance.last_shares(), (std::vector<double>{0.5, 0.5}));
}

// silodem_param_ab alternates a team of 1 with a team of 2 on one simulation: each return
// to 2 threads must start from the shares it had learnt, not from even ones.
TEST(ThreadBalance, ATeamSizeMetAgainKeepsItsShares) {
  ThreadBalance balance;
  balance.shares(2);
  for (int k = 0; k < 200; ++k) {
    balance.record(0, 100, 1.0);  // thread 0 twice as fast as thread 1
    balance.record(1, 100, 2.0);
    balance.update();
  }
  const std::vector<double> learnt = balance.shares(2);
  EXPECT_NEAR(learnt[0], 2.0 / 3.0, 1e-9);  // speeds 100 and 50 per second
  EXPECT_EQ(balance.shares(1), (std::vector<double>{1.0}));
  EXPECT_EQ(balance.shares(2), learnt);
  // A size never met starts even.
  EXPECT_EQ(balance.shares(3), (std::vector<double>(3, 1.0 / 3.0)));
}

}  // namespace
}  // namespace silodem
