#pragma once
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <memory>

#include "team_barrier.hpp"
#include "thread_blocks.hpp"

namespace silodem {

/// Per-block completion marks of the fused step, one cache line each: a block is drifted or
/// paired in sweep `epoch` once its mark holds that epoch (release/acquire: the data written
/// before the mark are visible to a thread that saw it).
class SweepMarks {
 public:
  SweepMarks() = default;
  // Marks are scratch of one sweep: a copy gets fresh ones (no epoch matches them).
  SweepMarks(const SweepMarks& o) { resize(o.size_); }
  SweepMarks& operator=(const SweepMarks& o) {
    if (this != &o) resize(o.size_);
    return *this;
  }
  SweepMarks(SweepMarks&&) = default;
  SweepMarks& operator=(SweepMarks&&) = default;

  void resize(int nblocks) {
    drifted_ = std::make_unique<Mark[]>(static_cast<std::size_t>(nblocks));
    paired_ = std::make_unique<Mark[]>(static_cast<std::size_t>(nblocks));
    size_ = nblocks;
  }
  int size() const { return size_; }
  std::atomic<long>& drifted(int b) { return drifted_[b].epoch; }
  std::atomic<long>& paired(int b) { return paired_[b].epoch; }

 private:
  struct alignas(64) Mark {
    std::atomic<long> epoch{-1};
  };
  std::unique_ptr<Mark[]> drifted_, paired_;
  int size_ = 0;
};

namespace detail {

/// What both directions of a run's sweep share: the run, its neighbours' marks, and the
/// drift and pairs calls that publish them.
template <class Drift, class Pairs>
struct RunSteps {
  int nblocks, f, l;
  SweepMarks& marks;
  long epoch;
  Drift& drift;
  Pairs& pairs;
  int team = omp_get_num_threads();

  bool mine(int b) const { return b >= f && b < l; }
  void wait(std::atomic<long>& mark) const {
    TeamBarrier::spin_until(team, [&] { return mark.load(std::memory_order_acquire) == epoch; });
  }
  void drift_blocks(int b0, int b1) {
    drift(b0, b1);
    for (int b = b0; b < b1; ++b) marks.drifted(b).store(epoch, std::memory_order_release);
  }
  void pair_block(int b) {
    pairs(b);
    marks.paired(b).store(epoch, std::memory_order_release);
  }
  /// Drifts even block e and, if it is this run's, e + 1 (else waits for that run's drift),
  /// then pairs e: pairs(e) reads and writes blocks e and e + 1.
  void pair_even(int e) {
    const bool next_mine = e + 1 < l;
    drift_blocks(e, next_mine ? e + 2 : e + 1);
    if (!next_mine && e + 1 < nblocks) wait(marks.drifted(e + 1));
    pair_block(e);
  }
};

/// The upward sweep of run [r.f, r.l) (sweep_run).
template <class Steps, class Finish>
void sweep_up(Steps& r, Finish& finish) {
  const int f = r.f, l = r.l, nblocks = r.nblocks;
  // A block is finished after the later of pairs(b - 1) and pairs(b), the two that write it:
  // for an even b > 0 that is pairs(b - 1) (its owner finishes both), else pairs(b).
  if (f % 2 == 1) r.drift_blocks(f, f + 1);  // a neighbouring run's even block waits for it
  const auto pair_odd = [&](int o) {
    if (!r.mine(o - 1)) r.wait(r.marks.paired(o - 1));
    r.pair_block(o);
    finish(o, o + 2);
  };
  // Where runs meet at an odd block, the run above pairs it after this run's last (even)
  // block: this run pairs that one after its first blocks instead of at the end of its sweep,
  // and the run above pairs its odd first block after its second even one, so neither waits.
  const int seam = (l - 1) % 2 == 0 && l < nblocks ? l - 1 : -1;
  bool seam_paired = false;
  const bool first_odd = f % 2 == 1 && f + 1 < l;
  for (int e = f + f % 2; e < l; e += 2) {
    if (e != seam || !seam_paired) r.pair_even(e);
    if (e == 0) finish(0, 1);
    if (e - 1 > f) pair_odd(e - 1);
    if (first_odd && e == f + 3) pair_odd(f);
    if (seam >= 0 && !seam_paired) {
      if (e != seam) r.pair_even(seam);
      seam_paired = true;
    }
  }
  if (first_odd && f + 3 >= l) pair_odd(f);
  // The run's last block, if odd, needs the next run's first (even) block paired.
  const int last = l - 1;
  if (last % 2 == 1) {
    if (!r.mine(last - 1)) r.wait(r.marks.paired(last - 1));
    if (last + 1 < nblocks) r.wait(r.marks.paired(last + 1));
    r.pair_block(last);
    finish(last, std::min(last + 2, nblocks));
  }
}

/// The downward sweep of run [r.f, r.l): from the top of the run down, with the same
/// dependencies, so the same bits. At the run's top the order meets the run above's upward
/// order of its first blocks: an even first block above is paired by that run first thing
/// (below), an odd one last. At the bottom, an even first block is paired first (the run
/// below, sweeping down, pairs its odd last block early), an odd one last (after the run
/// below's even last block, which that run pairs first).
template <class Steps, class Finish>
void sweep_down(Steps& r, Finish& finish) {
  const int f = r.f, l = r.l, nblocks = r.nblocks;
  const bool early_bottom = f % 2 == 0 && f > 0;
  if (f % 2 == 1) r.drift_blocks(f, f + 1);  // the run below's last (even) block reads it
  if (early_bottom) r.pair_even(f);
  // Even blocks from the top down, each followed by the odd block above it (its even
  // neighbours are then both paired) and that one's finish, which completes both.
  for (int e = (l - 1) / 2 * 2; e >= f; e -= 2) {
    if (e != f || !early_bottom) r.pair_even(e);
    const int o = e + 1;
    if (o < l) {
      if (o + 1 < nblocks && !r.mine(o + 1)) r.wait(r.marks.paired(o + 1));
      r.pair_block(o);
      finish(o, std::min(o + 2, nblocks));
    }
    if (e == 0) finish(0, 1);
  }
  // An odd first block: after the run below's even last block and its own even neighbour.
  if (f % 2 == 1) {
    r.wait(r.marks.paired(f - 1));
    if (f + 1 < nblocks && !r.mine(f + 1)) r.wait(r.marks.paired(f + 1));
    r.pair_block(f);
    finish(f, std::min(f + 2, nblocks));
  }
}

}  // namespace detail

/// Which way a run's sweep goes. The fused step alternates: each thread then starts on the
/// blocks it touched last, still in its cache (the same bits either way).
enum class SweepDirection { kUp, kDown };

/// One thread's part of the fused step over its run of blocks [run.first, run.last):
/// drift(b0, b1) kick-drifts the particles of blocks [b0, b1), pairs(b) adds block b's pair
/// forces, finish(b0, b1) does what needs the forces of blocks [b0, b1) complete (walls, the
/// next step's report). Neighbouring blocks are drifted and finished in one call: their
/// particles are contiguous, and a longer range wastes less of the last SIMD vector.
///
/// The order is the colour order's dependency graph, not the colour order itself: a block
/// writes its own and the next block column, so pairs(b) of an odd b runs after pairs(b - 1)
/// and pairs(b + 1), as when the even colour runs first. Every particle's forces are then summed
/// in the same order as colour by colour (the same bits), whatever the thread count, while
/// each block's particles are drifted, paired and finished together: the sweep goes
/// 0, 2, 1, 4, 3, ... Across the ends of a run it waits on the neighbouring runs' marks
/// instead of a barrier per colour. The runs cover every block once; the caller waits for the
/// whole team after the sweep. `direction` kDown sweeps the run from its top down with the
/// same dependencies (detail::sweep_down).
template <class Drift, class Pairs, class Finish>
void sweep_run(int nblocks, BlockRun run, SweepMarks& marks, long epoch, Drift&& drift,
               Pairs&& pairs, Finish&& finish, SweepDirection direction = SweepDirection::kUp) {
  if (run.first >= run.last) return;
  detail::RunSteps<Drift, Pairs> r{nblocks, run.first, run.last, marks, epoch, drift, pairs};
  if (direction == SweepDirection::kDown)
    detail::sweep_down(r, finish);
  else
    detail::sweep_up(r, finish);
}

}  // namespace silodem
