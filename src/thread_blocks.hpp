#pragma once
#include <cstddef>
#include <span>
#include <utility>

#include "neighbor_list.hpp"

namespace silodem {

/// The blocks [first, last) thread t of nt works on in every colour: one contiguous run with
/// about 1/nt of the list's estimated work (NeighborList::block_work), within half a block at
/// each end (a run may start at an odd block: block_sweep.hpp). Runs far apart keep threads
/// off each other's cache lines, and the same run in the integrator keeps a thread on the
/// particles it wrote. Which thread takes a block never changes a result (blocks of one
/// colour are independent).
struct BlockRun {
  int first = 0, last = 0;
};
BlockRun thread_block_run(const NeighborList& list, int t, int nt);
/// The same with thread s taking the fraction shares[s] of the work (the fractions of all nt
/// threads, summing to 1): a faster core takes more.
BlockRun thread_block_run(const NeighborList& list, int t, int nt, std::span<const double> shares);

/// Estimated work of the blocks [run.first, run.last).
long run_work(const NeighborList& list, BlockRun run);

/// The storage range of the particles of thread t's run when the store is in the list's row
/// order (after a re-sort), else an even split of n: the integrator's share.
std::pair<long, long> thread_particle_share(const NeighborList& list, std::size_t n, int t,
                                            int nt);

}  // namespace silodem
