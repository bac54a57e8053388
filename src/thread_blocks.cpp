#include "thread_blocks.hpp"

#include <algorithm>

namespace silodem {

namespace {

long block_work(const NeighborList& list, int b) {
  return b < static_cast<int>(list.block_work.size())
             ? list.block_work[b]
             : list.row_begin[list.block_row_begin[b + 1]] - list.row_begin[list.block_row_begin[b]];
}

/// Each block goes to the thread whose share of the work holds the block's middle: owners
/// never decrease, so each thread's blocks are contiguous. A run may start at an odd block
/// (the run below then pairs its last, even block early in its sweep: block_sweep.hpp), so
/// a run's work is within half a block of its share at each end.
/// owner_of(2 x middle, 2 x total work) names the thread of a block.
template <class Owner>
BlockRun run_of(const NeighborList& list, int t, int nt, Owner&& owner_of) {
  const int nblocks = static_cast<int>(list.block_row_begin.size()) - 1;
  if (nt <= 1 || nblocks <= 0) return {0, std::max(nblocks, 0)};
  long total = 0;
  for (int b = 0; b < nblocks; ++b) total += block_work(list, b);
  total = std::max(total, 1L);
  BlockRun run{nblocks, nblocks};
  long before = 0;
  bool started = false;
  for (int b = 0; b < nblocks; ++b) {
    const long e = block_work(list, b);
    const long owner = std::min<long>(nt - 1, owner_of(2 * before + e, 2 * total));
    if (owner >= t && !started) {
      run.first = b;
      started = true;
    }
    if (owner > t) {
      run.last = b;
      break;
    }
    before += e;
  }
  if (!started) run.first = run.last = nblocks;
  return run;
}

}  // namespace

BlockRun thread_block_run(const NeighborList& list, int t, int nt) {
  // Integer arithmetic: equal shares split at exactly the same blocks on every machine.
  return run_of(list, t, nt, [nt](long middle, long total) { return middle * nt / total; });
}

BlockRun thread_block_run(const NeighborList& list, int t, int nt,
                          std::span<const double> shares) {
  if (static_cast<int>(shares.size()) != nt) return thread_block_run(list, t, nt);
  return run_of(list, t, nt, [&](long middle, long total) {
    const double at = static_cast<double>(middle) / static_cast<double>(total);
    double end = 0.0;
    for (int s = 0; s < nt; ++s)
      if (at < (end += shares[s])) return static_cast<long>(s);
    return static_cast<long>(nt - 1);
  });
}

long run_work(const NeighborList& list, BlockRun run) {
  long w = 0;
  for (int b = run.first; b < run.last; ++b) w += block_work(list, b);
  return w;
}

std::pair<long, long> thread_particle_share(const NeighborList& list, std::size_t n, int t,
                                            int nt) {
  const long total = static_cast<long>(n);
  if (nt <= 1) return {0, total};
  if (!list.rows_in_storage_order || list.num_rows() != n)
    return {total * t / nt, total * (t + 1) / nt};
  const BlockRun run = thread_block_run(list, t, nt);
  const long lo = t == 0 ? 0 : list.block_row_begin[run.first];
  const long hi = t == nt - 1 ? total : list.block_row_begin[run.last];
  return {lo, hi};
}

}  // namespace silodem
