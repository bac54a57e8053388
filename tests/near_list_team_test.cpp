// The near list filtered by a team (NeighborList::filter_team): whatever the team size and
// however the blocks are split among its threads (empty runs, single blocks, odd starts),
// every array is bit for bit what one thread filtering all blocks gives, and so is the
// history written back into the candidates.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include "team_loop.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

using From = NeighborList::FilterFrom;

/// The reference scene after some flow: histories exist and grains have moved since the last
/// filter, so a refilter keeps a set different from the one it starts from.
Simulation flowed_reference() {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  Simulation sim(test::reference_params(d), test::store_from(d));
  sim.setup();
  sim.advance(300, [] { return true; });
  return sim;
}

/// Run boundaries for `parts` threads over nblocks blocks: sorted, from 0 to nblocks, with
/// repeats (empty runs) and odd positions.
std::vector<int> random_bounds(int parts, int nblocks, std::mt19937& rng) {
  std::uniform_int_distribution<int> at(0, nblocks);
  std::vector<int> b(static_cast<std::size_t>(parts) + 1);
  for (int& x : b) x = at(rng);
  b.front() = 0;
  b.back() = nblocks;
  std::sort(b.begin(), b.end());
  return b;
}

/// Filters `list` from `cand` on a team of bounds.size() - 1 threads, thread t taking the
/// blocks [bounds[t], bounds[t + 1]).
void filter_on_team(NeighborList& list, NeighborList& cand, const ParticleStore& s, double reach,
                    From from, const std::vector<int>& bounds) {
  const int parts = static_cast<int>(bounds.size()) - 1;
  const int before = omp_get_max_threads();
  omp_set_num_threads(parts);
  run_team(parts > 1, [&] {
    ASSERT_EQ(omp_get_num_threads(), parts);
    const int t = omp_get_thread_num();
    list.filter_team(cand, s, reach, from, bounds[t], bounds[t + 1]);
  });
  omp_set_num_threads(before);
}

/// Each named array of a and b holds the same elements. The doubles are compared as
/// values: each is a copy, never the result of arithmetic.
template <class... Members>
void expect_same_arrays(const NeighborList& a, const NeighborList& b, const char* names,
                        Members... members) {
  int k = 0;
  const auto check = [&](auto member) {
    EXPECT_TRUE(a.*member == b.*member) << "array " << k << " of " << names;
    ++k;
  };
  (check(members), ...);
}

void expect_same_lists(const NeighborList& a, const NeighborList& b) {
  using L = NeighborList;
  expect_same_arrays(a, b, "partner, pair_owner, source, row_begin, owner, block_row_begin",
                     &L::partner, &L::pair_owner, &L::source, &L::row_begin, &L::owner,
                     &L::block_row_begin);
  expect_same_arrays(a, b, "block_window_begin, group_windows, block_work",
                     &L::block_window_begin, &L::group_windows, &L::block_work);
  expect_same_arrays(a, b, "meff, radius_j, hist_x, hist_y", &L::meff, &L::radius_j, &L::hist_x,
                     &L::hist_y);
}

struct Filtered {
  NeighborList list, cand;
};

/// Filters copies of (list, cand) with the given bounds.
Filtered filtered(const NeighborList& list, const NeighborList& cand, const ParticleStore& s,
                  double reach, From from, const std::vector<int>& bounds) {
  Filtered f{list, cand};
  filter_on_team(f.list, f.cand, s, reach, from, bounds);
  return f;
}

TEST(NearListTeam, RefilterIsTheSameForAnyTeamAndSplit) {
  const Simulation sim = flowed_reference();
  const ParticleStore& s = sim.store();
  const double reach = sim.params().neighbor.near_skin;
  const int nblocks = static_cast<int>(sim.list().block_row_begin.size()) - 1;
  ASSERT_GT(nblocks, 8);
  const Filtered one = filtered(sim.list(), sim.candidates(), s, reach, From::kRefilter, {0, nblocks});
  // The refilter did something: it kept entries with a history and left some out.
  ASSERT_GT(one.list.num_pairs(), 0u);
  ASSERT_LT(one.list.num_pairs(), one.cand.num_pairs());
  ASSERT_TRUE(std::any_of(one.list.hist_x.begin(), one.list.hist_x.end(),
                          [](double h) { return h != 0.0; }));
  std::mt19937 rng(20261220);
  for (const int parts : {2, 3, 7}) {
    for (int trial = 0; trial < 4; ++trial) {
      const std::vector<int> bounds = random_bounds(parts, nblocks, rng);
      SCOPED_TRACE(::testing::Message() << parts << " threads, trial " << trial);
      const Filtered team = filtered(sim.list(), sim.candidates(), s, reach, From::kRefilter, bounds);
      expect_same_lists(team.list, one.list);
      EXPECT_TRUE(team.cand.hist_x == one.cand.hist_x);
      EXPECT_TRUE(team.cand.hist_y == one.cand.hist_y);
    }
  }
}

TEST(NearListTeam, FilterAfterABuildIsTheSameForAnyTeamAndSplit) {
  const Simulation sim = flowed_reference();
  const ParticleStore& s = sim.store();
  const NeighborList fresh;  // a build's filter starts from an empty list
  const int nblocks = static_cast<int>(sim.candidates().block_row_begin.size()) - 1;
  std::mt19937 rng(7);
  for (const double reach : {sim.params().neighbor.near_skin,
                             std::numeric_limits<double>::infinity()}) {
    SCOPED_TRACE(::testing::Message() << "reach " << reach);
    const Filtered one = filtered(fresh, sim.candidates(), s, reach, From::kBuild, {0, nblocks});
    if (reach > 1.0) {
      EXPECT_EQ(one.list.num_pairs(), sim.candidates().num_pairs());
    }
    for (const int parts : {2, 3, 7}) {
      const std::vector<int> bounds = random_bounds(parts, nblocks, rng);
      SCOPED_TRACE(::testing::Message() << parts << " threads");
      expect_same_lists(filtered(fresh, sim.candidates(), s, reach, From::kBuild, bounds).list,
                        one.list);
    }
  }
}

}  // namespace
}  // namespace silodem
