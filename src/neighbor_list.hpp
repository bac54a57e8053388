#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cell_grid.hpp"
#include "cell_sort.hpp"
#include "default_init_vector.hpp"
#include "particle_store.hpp"

namespace silodem {

/// Whether two centres (dx, dy) apart are closer than `cut`: with cut = R_i + R_j the contact
/// test of the pair pass (touching exactly is no contact), with a reach added the near list's.
inline bool closer_than(double dx, double dy, double cut) {
  return dx * dx + dy * dy < cut * cut;
}

/// Half Verlet list with per-pair tangential history, stored row by row in cell-key order.
///
/// A pair (i, j) is listed once, in the row of the particle whose cell comes first in the
/// half stencil {same cell (later position), E, NE, SE, N}; rows of one block are contiguous.
/// The history (hist_x, hist_y) of a row-i entry is s seen from i (n points from j to i).
class NeighborList {
 public:
  /// The per-entry arrays in their own slots of one StaggeredAllocator family: the pair pass
  /// reads and writes them entry by entry together.
  NeighborList();

  std::vector<Index> owner;       // storage index of the particle of each row
  std::vector<Index> row_begin;   // entries of row p are [row_begin[p], row_begin[p + 1])
  // The per-entry arrays grow without being zeroed: every entry is written before it is read
  // (the near list holds room for every candidate and fills it at each filter).
  StaggeredDefaultInitVector<Index> partner;     // storage index of j
  StaggeredDefaultInitVector<Index> pair_owner;  // storage index of i (the row's owner), per entry
  StaggeredDefaultInitVector<double> meff;       // LAMMPS effective mass of the pair (constant per pair)
  // Radius of j, per entry: a contiguous load in the force pass instead of a gather (the
  // row owner's comes from its particle, which the pass loads through a window).
  StaggeredDefaultInitVector<double> radius_j;
  // Zero for every pair that did not touch when last evaluated.
  StaggeredDefaultInitVector<double> hist_x, hist_y;
  // Per group of 8 entries of a block (groups counted from the block's first entry), found
  // at each build: the first particles of two windows of 8 consecutive storage indices that
  // hold all 8 partners, and of one that holds all 8 row owners; -1 where they do not fit
  // (the pair pass then gathers). Groups of block b start at block_window_begin[b]; each
  // block has an even number of them (the pair pass takes 16 entries at a time), so its last
  // one may stand for no entries (all -1).
  using GroupWindows = std::array<Index, 3>;  // partners' first and second window, owners'
  std::vector<GroupWindows> group_windows;
  std::vector<Index> block_window_begin;
  std::vector<Index> block_row_begin;                                 // rows of block b
  std::array<std::vector<int>, CellGrid::kNumColours> colour_blocks;  // non-empty blocks
  bool rows_in_storage_order = false;  // owner[r] == r for every row (store in cell order)
  // For a near list (filter_team): the entry of the candidate list each entry was copied
  // from; empty for a list built from the cells.
  StaggeredDefaultInitVector<Index> source;
  // filter_team's marks of the candidates it keeps (kept to reuse the memory), with a few
  // bytes of slack past them: its row count reads them a whole vector at a time.
  std::vector<std::uint8_t> keep_marks;
  // Estimated cost of each block's pair pass (entries + 3 per entry with a history, at the
  // last build, filter or refresh): the threads' runs are balanced on it.
  std::vector<long> block_work;

  std::size_t num_rows() const { return owner.size(); }
  std::size_t num_pairs() const { return partner.size(); }
  /// Bytes held by the arrays (capacities).
  std::size_t bytes() const;

  /// Builds from a cell sort of the current positions. Pairs with r <= R_i + R_j + skin are
  /// listed (frozen-frozen pairs never). History is carried over from `old` for pairs present
  /// in both, where old_index[i] is the storage index that particle i had when `old` was built.
  /// `parallel`: whether the blocks may be built by the OpenMP team.
  void build(const CellGrid& grid, const CellSort& cells, const ParticleStore& store, double skin,
             const NeighborList& old, std::span<const Index> old_index, bool parallel = true);

  /// What a filter starts from: fresh candidates (a build: the rows and blocks are copied
  /// and the candidates already hold the history) or the candidates this list was filtered
  /// from before (a refilter: the history moves back into them first).
  enum class FilterFrom { kBuild, kRefilter };
  /// Makes this the near list of `candidates`: its entries within `reach` of touching at the
  /// store's positions (r < R_i + R_j + reach), and those with a history, in the candidates'
  /// order, with their history; the same rows and blocks. Every other candidate is then
  /// farther than reach from touching and has no history. An infinite reach keeps them all.
  /// Called by every thread of a team (or by one thread alone), each with its own run of
  /// blocks [first_block, last_block): the runs must cover every block once. Each thread
  /// filters its blocks' entries, so they stay in the cache of the thread that sweeps them;
  /// the result does not depend on the runs. A refilter first writes the history back into
  /// the candidates (their entries that this list does not hold get zero).
  void filter_team(NeighborList& candidates, const ParticleStore& store, double reach,
                   FilterFrom from, int first_block, int last_block);

  /// Entries per window group.
  static constexpr int kWindowGroup = 8;
  /// Particles per window (two of 8 hold the partners of 91 % of the groups of the
  /// reference scene; two of 16, 99 %, but their extra loads cost more than the gathers saved).
  static constexpr int kWindow = 8;
  /// Sets group_windows from the partners, owners and blocks (n particles in the store);
  /// `parallel` as for build.
  void refresh_group_windows(std::size_t n, bool parallel = true);
  /// Group windows of block b alone, from group first_group on (group_windows sized).
  void refresh_block_windows(std::size_t b, std::size_t n, Index first_group);
  /// Window groups of a block of `entries` entries.
  static Index window_groups(Index entries);
  /// Sets the block work estimates from the history (after it was filled in from outside).
  void refresh_block_work();
  /// The work estimate of block b (NeighborList::block_work).
  long block_work_of(std::size_t b) const;
  /// Whether entry k has a history, i.e. touched when last evaluated.
  bool has_history(std::size_t k) const { return hist_x[k] != 0.0 || hist_y[k] != 0.0; }
  /// Whether entry k touches at the store's positions: the pair pass's test and arithmetic
  /// (touching exactly is no contact).
  bool touches(std::size_t k, const ParticleStore& s) const;
  /// History of the pair (i, j) as seen from i, or {0, 0} when the pair is not listed.
  std::array<double, 2> history(Index i, Index j) const;
  /// Row of each storage index (-1 if none).
  std::vector<Index> row_of_particle(std::size_t n) const;

 private:
  // filter_team's kept entries per thread (slot t + 1), shared by the team.
  std::vector<Index> part_pairs_;
  void begin_filter(const NeighborList& candidates, FilterFrom from, int parts);
  void end_filter();
  Index kept_before(std::size_t part) const;  // entries kept by the parts before `part`
};

}  // namespace silodem
