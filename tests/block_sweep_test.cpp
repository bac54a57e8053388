// The fused step's schedule (block_sweep.hpp), checked on a log of its calls: every block is
// drifted, paired and finished exactly once per sweep, and in an order that keeps the colour
// order's sums: a block drifted before any pairs read it, an odd block's pairs after both
// (even) neighbours', a block finished after both pair passes that write it. Many block
// counts, team sizes (oversubscribed included) and splits into runs (at even and odd
// blocks, as the step makes them, and empty runs too), with uneven work per call to vary the
// timing; upwards, downwards and alternating, as the step does, on the same marks.
#include "block_sweep.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace silodem {
namespace {

/// Start and end ticks of each call on one shared clock (end(a) < start(b): a before b).
struct CallLog {
  explicit CallLog(int n)
      : start(std::make_unique<std::atomic<long>[]>(n)),
        end(std::make_unique<std::atomic<long>[]>(n)),
        calls(std::make_unique<std::atomic<int>[]>(n)) {
    for (int b = 0; b < n; ++b) start[b] = end[b] = -1, calls[b] = 0;
  }
  std::unique_ptr<std::atomic<long>[]> start, end;
  std::unique_ptr<std::atomic<int>[]> calls;
};

/// Some work proportional to a pseudo-random weight, so threads drift apart in time.
void busy(int weight) {
  volatile double x = 1.0;
  for (int k = 0; k < 200 * weight; ++k) x = x * 1.0000001 + 1e-9;
}

/// Splits [0, nblocks) into nt contiguous runs at the given boundaries.
std::vector<BlockRun> runs_from(const std::vector<int>& cuts) {
  std::vector<BlockRun> runs;
  for (std::size_t t = 0; t + 1 < cuts.size(); ++t) runs.push_back({cuts[t], cuts[t + 1]});
  return runs;
}

/// Which sweep each epoch runs; kAlternate is the step's: downwards in odd epochs.
enum class Direction { kUp, kDown, kAlternate };

void check_sweep(int nblocks, const std::vector<BlockRun>& runs, unsigned seed,
                 Direction direction = Direction::kUp) {
  const int nt = static_cast<int>(runs.size());
  CallLog drift(nblocks), pairs(nblocks), finish(nblocks);
  std::atomic<long> clock{0};
  std::mt19937 rng(seed);
  std::vector<int> weight(nblocks);
  for (int& w : weight) w = static_cast<int>(rng() % 8);
  const auto stamp = [&](CallLog& log, int b, auto&& body) {
    log.start[b] = clock.fetch_add(1);
    body();
    log.end[b] = clock.fetch_add(1);
    ++log.calls[b];
  };
  SweepMarks marks;
  marks.resize(nblocks);
  for (long epoch = 1; epoch <= 3; ++epoch) {  // later sweeps reuse the marks
    const bool down = direction == Direction::kDown ||
                      (direction == Direction::kAlternate && epoch % 2 == 1);
    for (int b = 0; b < nblocks; ++b) drift.calls[b] = pairs.calls[b] = finish.calls[b] = 0;
#pragma omp parallel num_threads(nt)
    {
      const BlockRun run = runs[omp_get_thread_num()];
      const auto drift_call = [&](int b0, int b1) {
        for (int b = b0; b < b1; ++b) stamp(drift, b, [&] { busy(weight[b]); });
      };
      const auto pairs_call = [&](int b) { stamp(pairs, b, [&] { busy(2 * weight[b]); }); };
      const auto finish_call = [&](int b0, int b1) {
        for (int b = b0; b < b1; ++b) stamp(finish, b, [&] { busy(weight[b] / 2); });
      };
      sweep_run(nblocks, run, marks, epoch, drift_call, pairs_call, finish_call,
                down ? SweepDirection::kDown : SweepDirection::kUp);
    }
    const std::string at = "nblocks " + std::to_string(nblocks) + " threads " + std::to_string(nt) +
                           " seed " + std::to_string(seed) + (down ? " down" : " up");
    for (int b = 0; b < nblocks; ++b) {
      ASSERT_EQ(drift.calls[b], 1) << "block " << b << " drifted, " << at;
      ASSERT_EQ(pairs.calls[b], 1) << "block " << b << " paired, " << at;
      ASSERT_EQ(finish.calls[b], 1) << "block " << b << " finished, " << at;
      // pairs(b) reads and writes blocks b and b + 1, after their kick-drift.
      EXPECT_LT(drift.end[b], pairs.start[b]) << "block " << b << ", " << at;
      if (b + 1 < nblocks) {
        EXPECT_LT(drift.end[b + 1], pairs.start[b]) << "block " << b << ", " << at;
      }
      // The colour order: even blocks' pairs before their odd neighbours'.
      if (b % 2 == 1) {
        EXPECT_LT(pairs.end[b - 1], pairs.start[b]) << "block " << b << ", " << at;
        if (b + 1 < nblocks) {
          EXPECT_LT(pairs.end[b + 1], pairs.start[b]) << "block " << b << ", " << at;
        }
      }
      // Finished after both passes that write it.
      EXPECT_LT(pairs.end[b], finish.start[b]) << "block " << b << ", " << at;
      if (b > 0) {
        EXPECT_LT(pairs.end[b - 1], finish.start[b]) << "block " << b << ", " << at;
      }
    }
  }
}

TEST(BlockSweep, EqualRunsKeepTheColourOrder) {
  for (int nblocks : {1, 2, 3, 8, 35})
    for (int nt : {1, 2, 3, 7}) {
      // Single blocks to threads in equal numbers (some runs may be empty), both ways in turn.
      std::vector<int> cuts{0};
      for (int t = 1; t < nt; ++t) cuts.push_back(nblocks * t / nt);
      cuts.push_back(nblocks);
      check_sweep(nblocks, runs_from(cuts), static_cast<unsigned>(nblocks * 10 + nt),
                  Direction::kAlternate);
    }
}

TEST(BlockSweep, AnySplitIntoRunsKeepsTheColourOrder) {
  // Odd starts and empty runs make threads wait on each other's marks in both directions.
  for (const Direction direction : {Direction::kUp, Direction::kDown, Direction::kAlternate}) {
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 60; ++trial) {
      const int nblocks = 1 + static_cast<int>(rng() % 20);
      const int nt = 1 + static_cast<int>(rng() % 5);
      std::vector<int> cuts{0};
      for (int t = 1; t < nt; ++t) cuts.push_back(static_cast<int>(rng() % (nblocks + 1)));
      cuts.push_back(nblocks);
      std::sort(cuts.begin() + 1, cuts.end() - 1);
      check_sweep(nblocks, runs_from(cuts), static_cast<unsigned>(trial), direction);
    }
  }
}

TEST(BlockSweep, OneThreadSweepsDownKeepTheColourOrder) {
  for (int nblocks = 1; nblocks <= 40; ++nblocks)
    check_sweep(nblocks, {{0, nblocks}}, static_cast<unsigned>(nblocks), Direction::kDown);
}

TEST(BlockSweep, EverySingleBlockSplitKeepsTheColourOrderBothWays) {
  // Two threads meeting at each block in turn: the seams at odd and at even blocks.
  for (int nblocks : {2, 3, 6, 9})
    for (int cut = 0; cut <= nblocks; ++cut)
      check_sweep(nblocks, {{0, cut}, {cut, nblocks}}, static_cast<unsigned>(cut),
                  Direction::kAlternate);
}

}  // namespace
}  // namespace silodem
