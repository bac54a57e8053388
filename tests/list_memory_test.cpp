#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "test_support.hpp"

namespace silodem {
namespace {

// The neighbour list is rebuilt every few hundred steps for days of simulated flow: its
// memory must follow its size, not grow with each rebuild. A rebuild that reused the arrays
// of an older list let them double their capacity whenever the list grew by a few entries.
TEST(ListMemory, RebuildsKeepTheListAtItsOwnSize) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  SimParams p = test::reference_params(d);
  // A skin this small rebuilds every few tens of steps on the flowing reference scene.
  p.neighbor.skin = 0.005;
  Simulation sim(p, test::store_from(d));
  sim.setup();
  const std::size_t pairs_at_setup = sim.list().num_pairs();
  const std::size_t bytes_at_setup = sim.list().bytes();
  const auto first = sim.rebuilds();
  std::size_t most_pairs = pairs_at_setup;
  for (int n = 0; n < 600; ++n) {
    sim.step();
    most_pairs = std::max(most_pairs, sim.list().num_pairs());
  }
  ASSERT_GE(sim.rebuilds() - first, 5) << "the run must rebuild its list several times";
  const NeighborList& l = sim.list();
  // Capacity equals size for a list built into fresh arrays; allow an allocator's rounding.
  EXPECT_LE(l.partner.capacity(), l.partner.size() + 16);
  EXPECT_LE(l.hist_x.capacity(), l.hist_x.size() + 16);
  // The whole list scales with its entries: 5 % covers the per-block arrays and the entries'
  // own change over the run (the largest list seen bounds it).
  EXPECT_LE(static_cast<double>(l.bytes()),
            1.05 * static_cast<double>(bytes_at_setup) * static_cast<double>(most_pairs) /
                static_cast<double>(pairs_at_setup))
      << "list bytes " << l.bytes() << " after " << sim.rebuilds() - first
      << " rebuilds, against " << bytes_at_setup << " after setup";
  std::printf("%lld rebuilds: list %zu B (%zu entries) after setup, %zu B (%zu entries) after\n",
              static_cast<long long>(sim.rebuilds() - first), bytes_at_setup, pairs_at_setup,
              l.bytes(), l.num_pairs());
}

}  // namespace
}  // namespace silodem
