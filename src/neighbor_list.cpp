#include "neighbor_list.hpp"

#include <algorithm>

#include "avx512_lanes.hpp"
#include "block_candidates.hpp"

namespace silodem {

NeighborList::NeighborList() {
  make_family(partner, pair_owner, meff, radius_j, hist_x, hist_y, source);
}

namespace {

/// Old history of (oi, oj) seen from oi, found in either row.
std::array<double, 2> lookup(const NeighborList& old, std::span<const Index> old_row, Index oi,
                             Index oj) {
  const auto n = static_cast<Index>(old_row.size());
  if (oi < 0 || oj < 0 || oi >= n || oj >= n) return {0.0, 0.0};
  if (const Index r = old_row[oi]; r >= 0)
    for (Index k = old.row_begin[r]; k < old.row_begin[r + 1]; ++k)
      if (old.partner[k] == oj) return {old.hist_x[k], old.hist_y[k]};
  if (const Index r = old_row[oj]; r >= 0)
    for (Index k = old.row_begin[r]; k < old.row_begin[r + 1]; ++k)
      if (old.partner[k] == oi) return {-old.hist_x[k], -old.hist_y[k]};
  return {0.0, 0.0};
}

}  // namespace

std::vector<Index> NeighborList::row_of_particle(std::size_t n) const {
  std::vector<Index> rows(n, -1);
  for (std::size_t p = 0; p < owner.size(); ++p) rows[owner[p]] = static_cast<Index>(p);
  return rows;
}

long NeighborList::block_work_of(std::size_t b) const {
  // A touching entry costs about 3 times a listed one (selection ~2.4 ns, evaluation and
  // scatter ~8 ns on the reference scene).
  const Index k0 = row_begin[block_row_begin[b]], k1 = row_begin[block_row_begin[b + 1]];
  const double* __restrict hx = hist_x.data();
  const double* __restrict hy = hist_y.data();
  long touched = 0;
  // has_history's test, vectorised.
#pragma omp simd reduction(+ : touched)
  for (Index k = k0; k < k1; ++k) touched += hx[k] != 0.0 || hy[k] != 0.0 ? 1 : 0;
  return (k1 - k0) + 3 * touched;
}

void NeighborList::refresh_block_work() {
  const std::size_t nblocks = block_row_begin.empty() ? 0 : block_row_begin.size() - 1;
  block_work.resize(nblocks);
  for (std::size_t b = 0; b < nblocks; ++b) block_work[b] = block_work_of(b);
}

Index NeighborList::window_groups(Index entries) {
  // Whole pairs of groups: the pair pass reads both halves of its last 16 entries.
  constexpr Index G = kWindowGroup;
  return 2 * ((entries + 2 * G - 1) / (2 * G));
}

void NeighborList::refresh_group_windows(std::size_t n, bool parallel) {
  const std::size_t nblocks = block_row_begin.empty() ? 0 : block_row_begin.size() - 1;
  block_window_begin.assign(nblocks + 1, 0);
  for (std::size_t b = 0; b < nblocks; ++b) {
    const Index k0 = row_begin[block_row_begin[b]], k1 = row_begin[block_row_begin[b + 1]];
    block_window_begin[b + 1] = block_window_begin[b] + window_groups(k1 - k0);
  }
  group_windows.resize(static_cast<std::size_t>(block_window_begin[nblocks]));
  // Blocks own disjoint runs of groups; a static schedule gives each thread the blocks whose
  // entries it placed (build).
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t b = 0; b < nblocks; ++b) refresh_block_windows(b, n, block_window_begin[b]);
}

void NeighborList::refresh_block_windows(std::size_t b, std::size_t n, Index first_group) {
  constexpr Index G = kWindowGroup, W = kWindow;
  const Index k0 = row_begin[block_row_begin[b]], k1 = row_begin[block_row_begin[b + 1]];
  std::fill(group_windows.begin() + first_group,
            group_windows.begin() + first_group + window_groups(k1 - k0), GroupWindows{-1, -1, -1});
  if (n < static_cast<std::size_t>(W)) return;
  const auto last_start = static_cast<Index>(n) - W;
  for (Index k = k0; k < k1; k += G) {
    const Index e = std::min(k + G, k1);
    auto& g = group_windows[static_cast<std::size_t>(first_group + (k - k0) / G)];
#if SILODEM_AVX512
    // A full group: the same windows from vector minima and maxima (the scalar code below
    // took a third of a refilter's time).
    if (e - k == G) {
      static_assert(G == 8, "one 256-bit vector of indices per group");
      using avx512::min8, avx512::max8;
      const auto load = [](const Index* a) {
        return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a));
      };
      const __m256i vj = load(&partner[k]), vo = load(&pair_owner[k]);
      const Index a = std::min(min8(vj), last_start);
      const Index c = std::max<Index>(max8(vj) - (W - 1), 0);
      const __m256i w = _mm256_set1_epi32(W);
      const __mmask8 in_a = _mm256_cmplt_epu32_mask(_mm256_sub_epi32(vj, _mm256_set1_epi32(a)), w);
      const __mmask8 in_c = _mm256_cmplt_epu32_mask(_mm256_sub_epi32(vj, _mm256_set1_epi32(c)), w);
      if ((in_a | in_c) == 0xff) g[0] = a, g[1] = c;
      const Index olo = min8(vo);
      if (max8(vo) - olo < W) g[2] = std::min(olo, last_start);
      continue;
    }
#endif
    const auto [lo, hi] = std::minmax_element(&partner[k], &partner[e]);
    // Windows inside the store: [a, a + W) from the lowest, [c, c + W) up to the highest.
    const Index a = std::min(*lo, last_start), c = std::max<Index>(*hi - (W - 1), 0);
    bool fits = true;
    for (Index q = k; q < e; ++q) {
      const Index j = partner[q];
      fits = fits && ((j >= a && j < a + W) || (j >= c && j < c + W));
    }
    if (fits) g[0] = a, g[1] = c;
    // The owners' window: a full group whose owners span fewer than W storage indices
    // (rows in storage order make them consecutive particles).
    const auto [olo, ohi] = std::minmax_element(&pair_owner[k], &pair_owner[e]);
    if (e - k == G && *ohi - *olo < W) g[2] = std::min(*olo, last_start);
  }
}

bool NeighborList::touches(std::size_t k, const ParticleStore& s) const {
  const Index i = pair_owner[k], j = partner[k];
  const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
  const double radsum = s.radius[i] + radius_j[k];
  return closer_than(dx, dy, radsum);
}

std::array<double, 2> NeighborList::history(Index i, Index j) const {
  const auto rows = row_of_particle(owner.size());
  return lookup(*this, rows, i, j);
}

std::size_t NeighborList::bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t colours = 0;
  for (const auto& c : colour_blocks) colours += b(c);
  return b(owner) + b(row_begin) + b(partner) + b(pair_owner) + b(meff) + b(radius_j) + b(hist_x) +
         b(hist_y) + b(source) + b(keep_marks) + b(group_windows) + b(block_window_begin) +
         b(block_row_begin) + colours;
}

void NeighborList::build(const CellGrid& grid, const CellSort& cells, const ParticleStore& store,
                         double skin, const NeighborList& old, std::span<const Index> old_index,
                         bool parallel) {
  const std::size_t n = store.size();
  const int nblocks = grid.num_blocks();
  owner.assign(cells.order.begin(), cells.order.end());
  rows_in_storage_order = true;
  for (std::size_t r = 0; r < owner.size(); ++r)
    if (owner[r] != static_cast<Index>(r)) rows_in_storage_order = false;
  block_row_begin.resize(static_cast<std::size_t>(nblocks) + 1);
  for (int b = 0; b <= nblocks; ++b) block_row_begin[b] = cells.cell_begin[grid.first_key(b)];
  for (auto& c : colour_blocks) c.clear();
  for (int b = 0; b < nblocks; ++b)
    if (block_row_begin[b + 1] > block_row_begin[b]) colour_blocks[grid.colour_of(b)].push_back(b);

  // Each block's candidates, found once in the list's order (row by row), and each row's count.
  // Static schedules: each thread then places the blocks it found, from its own cache (dynamic
  // ones handed half of them to the other core, which cost as much as the work with the vCPUs
  // far apart).
  std::vector<Index> count(n, 0);
  std::vector<DefaultInitVector<Index>> found(static_cast<std::size_t>(nblocks));
#pragma omp parallel if (parallel)
  {
    StencilBuffer scratch;
#pragma omp for schedule(static)
    for (int b = 0; b < nblocks; ++b)
      find_block_candidates(grid, cells, store, skin, b, found[static_cast<std::size_t>(b)], count,
                            scratch);
  }
  // Scan.
  row_begin.resize(n + 1);
  row_begin[0] = 0;
  for (std::size_t p = 0; p < n; ++p) row_begin[p + 1] = row_begin[p] + count[p];
  const std::size_t pairs = static_cast<std::size_t>(row_begin[n]);
  partner.resize(pairs);
  pair_owner.resize(pairs);
  meff.resize(pairs);
  radius_j.resize(pairs);
  hist_x.resize(pairs);
  hist_y.resize(pairs);
  // Place, carrying history by pair identity.
  const std::vector<Index> old_row = old.row_of_particle(old.owner.size());
#pragma omp parallel for schedule(static) if (parallel)
  for (int b = 0; b < nblocks; ++b) {
    const Index* j_of = found[static_cast<std::size_t>(b)].data();
    for (Index p = block_row_begin[b]; p < block_row_begin[b + 1]; ++p) {
      const Index i = owner[p];
      for (Index k = row_begin[p]; k < row_begin[p + 1]; ++k) {
        const Index j = *j_of++;
        partner[k] = j;
        pair_owner[k] = i;
        // LAMMPS's effective mass: a frozen partner counts as infinitely heavy.
        const double mi = store.mass[i], mj = store.mass[j];
        meff[k] = store.frozen[i] ? mj : (store.frozen[j] ? mi : mi * mj / (mi + mj));
        radius_j[k] = store.radius[j];
        const auto h = old_index.empty() ? std::array<double, 2>{0.0, 0.0}
                                         : lookup(old, old_row, old_index[i], old_index[j]);
        hist_x[k] = h[0];
        hist_y[k] = h[1];
      }
    }
  }
  refresh_group_windows(n, parallel);
  refresh_block_work();
}

}  // namespace silodem
