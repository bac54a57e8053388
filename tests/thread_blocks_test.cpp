// The threads' shares of the pair blocks and of the particles: every block and particle in
// exactly one share, shares contiguous and in thread order, and the block work balanced.
#include "thread_blocks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "test_support.hpp"

namespace silodem {
namespace {

long block_work_of(const NeighborList& list, int b) {
  return run_work(list, {b, b + 1});
}

/// The reference scene's list after setup, with its block count, total work and the largest
/// work of one block: a block goes to the thread whose share holds its middle, so a run may
/// differ from its share by at most half a block at each end, at most the largest block.
struct ReferenceBlocks {
  ReferenceBlocks()
      : d(read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2)),
        sim(test::reference_params(d), test::store_from(d)) {
    sim.setup();
    nblocks = static_cast<int>(sim.list().block_row_begin.size()) - 1;
    for (int b = 0; b < nblocks; ++b) total += block_work_of(sim.list(), b);
    for (int b = 0; b < nblocks; ++b) largest = std::max(largest, block_work_of(sim.list(), b));
  }
  LammpsData d;
  Simulation sim;
  int nblocks = 0;
  long total = 0, largest = 0;
};

TEST(ThreadBlocks, RunsCoverEveryBlockOnceInOrderAndBalanceTheWork) {
  const ReferenceBlocks ref;
  const NeighborList& list = ref.sim.list();
  const int nblocks = ref.nblocks;
  const long total = ref.total, largest = ref.largest;
  ASSERT_GT(nblocks, 8);
  for (int nt = 1; nt <= 8; ++nt) {
    int next = 0;
    for (int t = 0; t < nt; ++t) {
      const BlockRun run = thread_block_run(list, t, nt);
      EXPECT_EQ(run.first, next) << "thread " << t << " of " << nt;
      EXPECT_LE(run.first, run.last);
      next = run.last;
      const double share = static_cast<double>(total) / nt;
      EXPECT_LE(std::abs(static_cast<double>(run_work(list, run)) - share),
                static_cast<double>(largest))
          << "thread " << t << " of " << nt;
    }
    EXPECT_EQ(next, nblocks) << nt << " threads";
  }
}

TEST(ThreadBlocks, ParticleSharesCoverTheStoreOnceInOrder) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  Simulation sim(test::reference_params(d), test::store_from(d));
  sim.setup();
  const std::size_t n = sim.store().size();
  ASSERT_TRUE(sim.list().rows_in_storage_order);
  for (int nt = 1; nt <= 8; ++nt) {
    long next = 0;
    for (int t = 0; t < nt; ++t) {
      const auto [lo, hi] = thread_particle_share(sim.list(), n, t, nt);
      EXPECT_EQ(lo, next) << "thread " << t << " of " << nt;
      EXPECT_LE(lo, hi);
      next = hi;
    }
    EXPECT_EQ(next, static_cast<long>(n)) << nt << " threads";
  }
}

// Unequal shares (a faster core takes more): still contiguous runs in thread order, covering
// every block once, each within the largest block of its share of the work.
TEST(ThreadBlocks, WeightedRunsFollowTheShares) {
  const ReferenceBlocks ref;
  const NeighborList& list = ref.sim.list();
  const int nblocks = ref.nblocks;
  const long total = ref.total, largest = ref.largest;
  const std::vector<std::vector<double>> cases = {
      {0.6, 0.4}, {0.4, 0.6}, {0.5, 0.5}, {0.2, 0.3, 0.5}, {0.1, 0.2, 0.3, 0.4}};
  for (const auto& shares : cases) {
    const int nt = static_cast<int>(shares.size());
    int next = 0;
    for (int t = 0; t < nt; ++t) {
      const BlockRun run = thread_block_run(list, t, nt, shares);
      EXPECT_EQ(run.first, next) << "thread " << t << " of " << nt;
      next = run.last;
      EXPECT_LE(std::abs(static_cast<double>(run_work(list, run)) - shares[t] * total),
                static_cast<double>(largest))
          << "thread " << t << " of " << nt;
    }
    EXPECT_EQ(next, nblocks) << nt << " threads";
  }
  // Equal shares split exactly where the unweighted runs do.
  for (int t = 0; t < 2; ++t) {
    const BlockRun even = thread_block_run(list, t, 2, std::vector<double>{0.5, 0.5});
    const BlockRun plain = thread_block_run(list, t, 2);
    EXPECT_EQ(even.first, plain.first);
    EXPECT_EQ(even.last, plain.last);
  }
}

}  // namespace
}  // namespace silodem
