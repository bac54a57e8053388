#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "test_support.hpp"

namespace silodem {
namespace {

using Pair = std::pair<ParticleId, ParticleId>;  // (smaller id, larger id)

Pair make_pair_of(ParticleId a, ParticleId b) { return a < b ? Pair{a, b} : Pair{b, a}; }

struct Case {
  unsigned seed;
  int block_w, block_h;
  double fill;  // grains' area fraction over the scatter region (> 1: heavily overlapping)
  double skin;
  ResortPolicy resort;
};

constexpr double kDMax = 1.15;  // one grain of this diameter is always present: fixes the cell

/// Grid domain [0, 20] x [0, 15]; grains scattered over [-2, 22] x [-2, 17], so some lie
/// outside the grid and are clamped; a row of touching frozen 0.1 d particles; and grains
/// exactly on cell edges and corners.
ParticleStore random_state(const Case& c, const CellGrid& grid, const Domain& dom) {
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> diam(0.85, kDMax), ux(dom.x_lo - 2, dom.x_hi + 2),
      uy(dom.y_lo - 2, dom.y_hi + 2), unit(0.0, 1.0);
  ParticleStore s;
  ParticleId id = 0;
  s.add({.id = id++, .x = 10.0, .y = 7.0, .radius = 0.5 * kDMax});
  const double area = (dom.x_hi - dom.x_lo + 4) * (dom.y_hi - dom.y_lo + 4);
  const int n = static_cast<int>(c.fill * area / (std::numbers::pi / 4.0));
  for (int k = 0; k < n; ++k) {
    const double d = diam(rng);
    s.add({.id = id++, .x = ux(rng), .y = uy(rng), .radius = 0.5 * d, .frozen = unit(rng) < 0.1});
  }
  // Frozen floor (frozen-frozen pairs within the cutoff everywhere along it).
  for (double x = 0.05; x < dom.x_hi; x += 0.1)
    s.add({.id = id++, .x = x, .y = 5.0, .radius = 0.05, .frozen = true});
  // Centres exactly on cell edges and corners, including the far grid edge and beyond.
  std::uniform_int_distribution<int> kx(-1, grid.ncx + 1), ky(-1, grid.ncy + 1);
  for (int k = 0; k < 60; ++k) {
    const double ex = grid.x_lo + kx(rng) * grid.cell, ey = grid.y_lo + ky(rng) * grid.cell;
    const int kind = k % 3;  // corner, vertical edge, horizontal edge
    s.add({.id = id++,
           .x = kind == 2 ? ux(rng) : ex,
           .y = kind == 1 ? uy(rng) : ey,
           .radius = 0.5 * diam(rng)});
  }
  return s;
}

/// The listing predicate, written exactly as the list writes it (same rounding).
bool within_cutoff(const ParticleStore& s, std::size_t i, std::size_t j, double skin) {
  const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
  const double cut = s.radius[i] + s.radius[j] + skin;
  return dx * dx + dy * dy <= cut * cut;
}

/// The contact predicate of the pair kernel (touching exactly is no contact).
bool in_contact(const ParticleStore& s, std::size_t i, std::size_t j) {
  const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
  const double radsum = s.radius[i] + s.radius[j];
  return dx * dx + dy * dy < radsum * radsum;
}

/// The colouring, checked directly (every non-empty block in its colour's list exactly once;
/// within one colour the particles written by different blocks, row owners and partners, are
/// disjoint), and the window groups of `list`.
void check_colouring_and_windows(const NeighborList& list, const ParticleStore& s,
                                 const CellGrid& g) {
  const std::size_t n = s.size();
  const int nb = g.num_blocks();
  std::vector<int> seen(static_cast<std::size_t>(nb), 0);
  std::size_t pairs_covered = 0;
  for (int colour = 0; colour < CellGrid::kNumColours; ++colour) {
    std::vector<int> writer(n, -1);  // block of this colour that writes each particle
    for (const int b : list.colour_blocks[colour]) {
      ++seen[b];
      EXPECT_EQ(g.colour_of(b), colour);
      for (Index row = list.block_row_begin[b]; row < list.block_row_begin[b + 1]; ++row) {
        auto claim = [&](Index q) {
          if (writer[q] != -1 && writer[q] != b)
            ADD_FAILURE() << "colour " << colour << ": particle id " << s.id[q]
                          << " written by blocks " << writer[q] << " and " << b;
          writer[q] = b;
        };
        claim(list.owner[row]);
        for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
          // The pair kernel writes through pair_owner[k] and partner[k].
          EXPECT_EQ(list.pair_owner[k], list.owner[row]) << "entry " << k;
          claim(list.pair_owner[k]);
          claim(list.partner[k]);
          ++pairs_covered;
        }
      }
    }
  }
  for (int b = 0; b < nb; ++b)
    EXPECT_EQ(seen[b], list.block_row_begin[b + 1] > list.block_row_begin[b] ? 1 : 0)
        << "block " << b;
  EXPECT_EQ(pairs_covered, list.num_pairs()) << "some pairs are in no coloured block";

  // Windows: a group's two partner windows and its owners' window lie in the store and hold
  // all its partners and owners; a group whose partners (owners) span fewer than kWindow
  // storage indices always gets windows (else the pair pass would silently gather them).
  constexpr Index G = NeighborList::kWindowGroup, W = NeighborList::kWindow;
  ASSERT_EQ(list.block_window_begin.size(), static_cast<std::size_t>(nb) + 1);
  for (int b = 0; b < nb; ++b) {
    const Index k0 = list.row_begin[list.block_row_begin[b]];
    const Index k1 = list.row_begin[list.block_row_begin[b + 1]];
    ASSERT_GE(list.block_window_begin[b + 1] - list.block_window_begin[b], (k1 - k0 + G - 1) / G)
        << "block " << b << " has fewer window groups than groups of entries";
    for (Index k = k0; k < k1; k += G) {
      const auto [a, c, o] = list.group_windows[static_cast<std::size_t>(
          list.block_window_begin[b] + (k - k0) / G)];
      const Index e = std::min(k + G, k1);
      // The owners' window: every owner of a full group inside it, or -1.
      const Index olo = *std::min_element(&list.pair_owner[k], &list.pair_owner[e]);
      const Index ohi = *std::max_element(&list.pair_owner[k], &list.pair_owner[e]);
      if (n >= static_cast<std::size_t>(W) && e - k == G && ohi - olo < W) {
        EXPECT_GE(o, 0) << "block " << b << " entry " << k << ": owners within " << W
                        << " indices but no window";
      }
      if (o >= 0) {
        EXPECT_EQ(e - k, G) << "a partial group has an owners' window";
        EXPECT_LE(o + W, static_cast<Index>(n));
        for (Index q = k; q < e; ++q)
          EXPECT_TRUE(list.pair_owner[q] >= o && list.pair_owner[q] < o + W)
              << "entry " << q << ": owner " << list.pair_owner[q] << " outside window " << o;
      }
      const Index lo = *std::min_element(&list.partner[k], &list.partner[e]);
      const Index hi = *std::max_element(&list.partner[k], &list.partner[e]);
      if (n >= static_cast<std::size_t>(W) && hi - lo < W) {
        EXPECT_GE(a, 0) << "block " << b << " entry " << k << ": partners within " << W
                        << " indices but no window";
      }
      if (a < 0) continue;
      EXPECT_LE(a + W, static_cast<Index>(n));
      EXPECT_GE(c, 0);
      EXPECT_LE(c + W, static_cast<Index>(n));
      for (Index q = k; q < e; ++q) {
        const Index j = list.partner[q];
        EXPECT_TRUE((j >= a && j < a + W) || (j >= c && j < c + W))
            << "entry " << q << ": partner " << j << " outside windows " << a << ", " << c;
      }
    }
  }
}

void check_case(const Case& c) {
  SCOPED_TRACE(::testing::Message() << "seed " << c.seed << " block " << c.block_w << "x"
                                    << c.block_h << " fill " << c.fill << " skin " << c.skin
                                    << " resort " << static_cast<int>(c.resort));
  SimParams p;
  p.domain = {0.0, 20.0, 0.0, 15.0};
  p.neighbor = {.skin = c.skin, .block_w = c.block_w, .block_h = c.block_h, .resort = c.resort};
  // Same cell rule as Simulation: 2 R_max + skin.
  const CellGrid grid = CellGrid::make(p.domain.x_lo, p.domain.x_hi, p.domain.y_lo, p.domain.y_hi,
                                       kDMax + c.skin, c.block_w, c.block_h);
  Simulation sim(p, random_state(c, grid, p.domain));
  ASSERT_EQ(sim.grid().cell, grid.cell);
  ASSERT_EQ(sim.grid().ncx, grid.ncx);
  ASSERT_EQ(sim.grid().ncy, grid.ncy);
  sim.rebuild();
  const ParticleStore& s = sim.store();
  const NeighborList& list = sim.candidates();
  const CellGrid& g = sim.grid();
  const std::size_t n = s.size();

  // Brute force.
  std::set<Pair> near, contacts;
  std::size_t frozen_near = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (s.frozen[i] && s.frozen[j]) {
        frozen_near += within_cutoff(s, i, j, c.skin) ? 1 : 0;
        continue;
      }
      if (within_cutoff(s, i, j, c.skin)) near.insert(make_pair_of(s.id[i], s.id[j]));
      if (in_contact(s, i, j)) contacts.insert(make_pair_of(s.id[i], s.id[j]));
    }
  ASSERT_GT(frozen_near, 0u) << "the state must contain frozen-frozen pairs within the cutoff";
  ASSERT_GT(contacts.size(), 0u);

  // The list: each pair once, never frozen-frozen.
  ASSERT_EQ(list.num_rows(), n);
  std::map<Pair, int> listed;
  std::set<Pair> listed_contacts;
  for (std::size_t row = 0; row < list.num_rows(); ++row) {
    const Index i = list.owner[row];
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
      const Index j = list.partner[k];
      ASSERT_NE(i, j);
      EXPECT_FALSE(s.frozen[i] && s.frozen[j]) << "frozen-frozen pair listed: ids " << s.id[i]
                                               << ", " << s.id[j];
      const Pair pr = make_pair_of(s.id[i], s.id[j]);
      ++listed[pr];
      if (in_contact(s, i, j)) listed_contacts.insert(pr);
      // The list's own test (the pair pass's arithmetic) agrees with the brute force's.
      EXPECT_EQ(list.touches(static_cast<std::size_t>(k), s), in_contact(s, i, j))
          << "entry " << k << ", ids " << s.id[i] << ", " << s.id[j];
    }
  }
  std::set<Pair> listed_set;
  for (const auto& [pr, count] : listed) {
    EXPECT_EQ(count, 1) << "pair (" << pr.first << ", " << pr.second << ") listed " << count
                        << " times";
    listed_set.insert(pr);
  }
  EXPECT_EQ(listed_contacts, contacts) << "contacts differ from the O(N^2) search";
  std::vector<Pair> missing;
  std::set_difference(near.begin(), near.end(), listed_set.begin(), listed_set.end(),
                      std::back_inserter(missing));
  EXPECT_TRUE(missing.empty()) << missing.size() << " pairs within the cutoff not listed, e.g. ("
                               << (missing.empty() ? 0 : missing[0].first) << ", "
                               << (missing.empty() ? 0 : missing[0].second) << ")";
  EXPECT_EQ(listed_set, near);

  // The order inside each row, which fixes the order of every particle's force sum: the
  // same cell's later positions, then the E, NE, SE and N cells' particles, each cell in
  // sorted order (the list build's documented order, walked here one pair at a time).
  {
    CellSort cells;
    cells.build(g, s.x, s.y, false);
    ASSERT_TRUE(std::equal(cells.order.begin(), cells.order.end(), list.owner.begin()));
    const std::array<std::array<int, 2>, 4> stencil{{{1, 0}, {1, 1}, {1, -1}, {0, 1}}};
    for (std::size_t p = 0; p < n; ++p) {
      const Index i = cells.order[p];
      const int cx = g.clamp_cx(s.x[i]), cy = g.clamp_cy(s.y[i]);
      const int k = g.cell_key(cx, cy);
      std::vector<Index> want;
      const auto consider = [&](Index j) {
        if (!(s.frozen[i] && s.frozen[j]) && within_cutoff(s, i, j, c.skin)) want.push_back(j);
      };
      for (Index q = static_cast<Index>(p) + 1; q < cells.cell_begin[k + 1]; ++q)
        consider(cells.order[q]);
      for (const auto& [ox, oy] : stencil) {
        const int nx = cx + ox, ny = cy + oy;
        if (nx < 0 || nx >= g.ncx || ny < 0 || ny >= g.ncy) continue;
        const int kn = g.cell_key(nx, ny);
        for (Index q = cells.cell_begin[kn]; q < cells.cell_begin[kn + 1]; ++q)
          consider(cells.order[q]);
      }
      const std::vector<Index> got(list.partner.begin() + list.row_begin[p],
                                   list.partner.begin() + list.row_begin[p + 1]);
      ASSERT_EQ(got, want) << "row " << p << " (id " << s.id[i] << ") in another order";
    }
  }

  // Blocks: the rows of block b are exactly the particles whose (clamped) cell is in block b.
  const int nb = g.num_blocks();
  ASSERT_EQ(list.block_row_begin.size(), static_cast<std::size_t>(nb) + 1);
  EXPECT_EQ(list.block_row_begin[0], 0);
  EXPECT_EQ(list.block_row_begin[nb], static_cast<Index>(n));
  auto block_of = [&](Index i) {
    const int cx = g.clamp_cx(s.x[i]), cy = g.clamp_cy(s.y[i]);
    return g.block_index(cx / g.block_w, cy / g.block_h);
  };
  for (int b = 0; b < nb; ++b)
    for (Index row = list.block_row_begin[b]; row < list.block_row_begin[b + 1]; ++row)
      ASSERT_EQ(block_of(list.owner[row]), b) << "row " << row;

  check_colouring_and_windows(list, s, g);

  // The near list: the candidates within near_skin of touching (and none with a history here,
  // right after a build), in the candidates' order, with the same rows and blocks.
  const NeighborList& nl = sim.list();
  const double reach = p.neighbor.near_skin;
  ASSERT_GT(reach, 0.0);
  ASSERT_EQ(nl.owner, list.owner);
  ASSERT_EQ(nl.block_row_begin, list.block_row_begin);
  ASSERT_EQ(nl.source.size(), nl.num_pairs());
  std::size_t want = 0;
  for (std::size_t k = 0; k < list.num_pairs(); ++k) {
    const Index i = list.pair_owner[k], j = list.partner[k];
    const double cut = s.radius[i] + s.radius[j] + reach;
    const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
    want += dx * dx + dy * dy < cut * cut ? 1 : 0;
  }
  EXPECT_EQ(nl.num_pairs(), want);
  EXPECT_LT(nl.num_pairs(), list.num_pairs()) << "the near list keeps every candidate";
  for (std::size_t row = 0; row < nl.num_rows(); ++row)
    for (Index q = nl.row_begin[row]; q < nl.row_begin[row + 1]; ++q) {
      const Index k = nl.source[q];
      ASSERT_TRUE(k >= list.row_begin[row] && k < list.row_begin[row + 1])
          << "near entry " << q << " comes from another row";
      if (q > nl.row_begin[row]) {
        EXPECT_LT(nl.source[q - 1], k) << "order changed at " << q;
      }
      EXPECT_EQ(nl.partner[q], list.partner[k]);
      EXPECT_EQ(nl.pair_owner[q], list.pair_owner[k]);
      EXPECT_EQ(nl.meff[q], list.meff[k]);
      EXPECT_EQ(nl.radius_j[q], list.radius_j[k]);
      const Index i = list.pair_owner[k], j = list.partner[k];
      const double cut = s.radius[i] + s.radius[j] + reach;
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      EXPECT_LT(dx * dx + dy * dy, cut * cut) << "near entry " << q << " is beyond reach";
    }
  // Every contact is in the near list.
  std::set<Pair> near_contacts;
  for (std::size_t row = 0; row < nl.num_rows(); ++row)
    for (Index q = nl.row_begin[row]; q < nl.row_begin[row + 1]; ++q)
      if (nl.touches(static_cast<std::size_t>(q), s))
        near_contacts.insert(make_pair_of(s.id[nl.pair_owner[q]], s.id[nl.partner[q]]));
  EXPECT_EQ(near_contacts, contacts);
  check_colouring_and_windows(nl, s, g);
}

TEST(NeighborList, MatchesBruteForceAndColouringIsValid) {
  int cases = 0;
  for (const unsigned seed : {1u, 2u, 3u})
    for (const int bw : {1, 2, 4})
      for (const int bh : {0, 3})
        for (const double fill : {0.2, 0.7, 1.5})
          for (const double skin : {0.2, 0.5})
            for (const ResortPolicy r : {ResortPolicy::kOnRebuild, ResortPolicy::kNever}) {
              check_case({seed, bw, bh, fill, skin, r});
              ++cases;
              if (HasFatalFailure()) return;
            }
  std::printf("%d random states checked\n", cases);
}

// Block shapes that do not tile the grid evenly (a narrow last block column and row) and
// blocks of one cell: the colouring must still hold at the ragged edges.
TEST(NeighborList, RaggedAndSingleCellBlocks) {
  for (const unsigned seed : {7u, 8u})
    for (const auto& [bw, bh] : {std::pair{1, 1}, std::pair{3, 2}, std::pair{5, 4}, std::pair{1, 5}})
      check_case({seed, bw, bh, 1.0, 0.2, ResortPolicy::kOnRebuild});
}

}  // namespace
}  // namespace silodem
