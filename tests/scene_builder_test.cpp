#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>

#include "scene_builder.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

/// The shared LAMMPS scene's geometry (silo_settle.in with w = 40).
Config reference_geometry() {
  Config c;
  c.silo.width = 90.0;
  c.silo.floor_y = 5.0;
  c.silo.small_centre = 25.0;
  c.silo.small_width = 4.0;
  c.silo.distance = 40.0;
  c.silo.large_width = 8.0;
  c.floor.particle_diameter = 0.1;
  validate_config(c);
  return c;
}

/// A silo small enough to settle in about a second (62 grains).
Config tiny_silo(std::uint64_t seed = 7) {
  Config c;
  c.seed = seed;
  c.silo.width = 12.0;
  c.silo.fill_height = 5.0;
  c.silo.small_centre = 3.5;
  c.silo.small_width = 3.0;
  c.silo.distance = 5.0;
  c.silo.large_width = 3.0;
  c.initial.packing_fraction = 0.45;
  c.initial.settle_dt = 1e-4;
  c.initial.settle_time_limit = 60.0;
  c.neighbor.parallel_min_particles = 0;  // tiny scene: keep the threaded path under test
  validate_config(c);
  return c;
}

using test::same_bits;

TEST(SceneBuilder, FloorEqualsTheLammpsReferenceFloorBitwise) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  std::vector<std::pair<double, double>> ref;
  for (const auto& a : d.atoms)
    if (a.frozen) ref.emplace_back(a.x, a.y);
  ASSERT_EQ(ref.size(), 778u);
  std::sort(ref.begin(), ref.end());

  const auto floor = make_floor(reference_geometry(), false, 1);
  ASSERT_EQ(floor.size(), ref.size());
  for (std::size_t k = 0; k < floor.size(); ++k) {
    EXPECT_EQ(std::memcmp(&floor[k].x, &ref[k].first, sizeof(double)), 0)
        << "floor particle " << k << ": x " << floor[k].x << " vs " << ref[k].first;
    EXPECT_EQ(std::memcmp(&floor[k].y, &ref[k].second, sizeof(double)), 0) << k;
    EXPECT_TRUE(floor[k].frozen);
    EXPECT_DOUBLE_EQ(floor[k].radius, 0.05);
  }
  // Plugged: the full row of 900, with the 122 plugs of LAMMPS's settle log.
  EXPECT_EQ(make_floor(reference_geometry(), true, 1).size(), 900u);
}

TEST(SceneBuilder, FillIsNonOverlappingInsideTheSiloAndSized) {
  const Config c = tiny_silo();
  const auto fill = make_fill(c);
  EXPECT_EQ(fill.size(), fill_grain_count(c));
  const double area = 0.25 * M_PI * (1.0 + 0.15 * 0.15 / 3.0);
  EXPECT_NEAR(static_cast<double>(fill.size()), 0.82 * 12.0 * 5.0 / area, 1.0);
  for (std::size_t i = 0; i < fill.size(); ++i) {
    const auto& a = fill[i];
    EXPECT_EQ(a.id, static_cast<ParticleId>(i) + 1);
    EXPECT_FALSE(a.frozen);
    EXPECT_GE(2.0 * a.radius, 0.85);
    EXPECT_LE(2.0 * a.radius, 1.15);
    EXPECT_GT(a.x - a.radius, 0.0);
    EXPECT_LT(a.x + a.radius, c.silo.width);
    EXPECT_GT(a.y - a.radius, c.silo.floor_y + 0.05);
    for (std::size_t j = 0; j < i; ++j) {
      const auto& b = fill[j];
      const double dx = a.x - b.x, dy = a.y - b.y, s = a.radius + b.radius;
      ASSERT_GT(dx * dx + dy * dy, s * s) << "grains " << a.id << " and " << b.id << " overlap";
    }
  }
}

TEST(SceneBuilder, FillIsReproducibleAndDependsOnTheSeed) {
  const auto a = make_fill(tiny_silo(7));
  const auto b = make_fill(tiny_silo(7));
  const auto c = make_fill(tiny_silo(8));
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::memcmp(&a[k].x, &b[k].x, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a[k].y, &b[k].y, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a[k].radius, &b[k].radius, sizeof(double)), 0);
    differs = differs || a[k].x != c[k].x || a[k].radius != c[k].radius;
  }
  EXPECT_TRUE(differs);
}

TEST(SceneBuilder, TinySedimentationSettlesOpensBothOrificesAndIsThreadIndependent) {
  const Config c = tiny_silo();
  std::vector<SettleReport> checks;
  omp_set_num_threads(2);
  const InitialState s2 = make_initial_state(c, [&](const SettleReport& r) { checks.push_back(r); });
  omp_set_num_threads(1);
  const InitialState s1 = make_initial_state(c);
  omp_set_num_threads(2);

  const SettleReport& r = s2.settle;
  EXPECT_TRUE(r.ran);
  EXPECT_TRUE(r.settled);
  EXPECT_LT(r.ke_per_grain, c.initial.ke_threshold);
  EXPECT_EQ(r.exits, 0);
  EXPECT_EQ(r.grains, fill_grain_count(c));
  ASSERT_FALSE(checks.empty());
  EXPECT_EQ(checks.back().steps, r.steps);
  EXPECT_GT(checks.front().ke_per_grain, c.initial.ke_threshold);

  // The plugs are gone: the floor is the open floor, and no grain sits below it.
  const auto open = make_floor(c, false, 1);
  const auto plugged = make_floor(c, true, 1);
  EXPECT_EQ(r.floor, open.size());
  EXPECT_EQ(r.plugs, plugged.size() - open.size());
  EXPECT_EQ(s2.store.size(), r.grains + open.size());
  for (std::size_t i = 0; i < s2.store.size(); ++i) {
    if (s2.store.frozen[i]) continue;
    EXPECT_GT(s2.store.y[i], c.silo.floor_y);
    EXPECT_LT(s2.store.y[i], c.silo.floor_y + 2.0 * c.silo.fill_height);
  }
  EXPECT_TRUE(std::is_sorted(s2.store.id.begin(), s2.store.id.end()));

  // The run's grid comes from the config alone.
  const Domain d = scene_domain(c);
  EXPECT_EQ(s2.domain.x_lo, d.x_lo);
  EXPECT_EQ(s2.domain.y_hi, d.y_hi);

  // Same bits on one thread and on two.
  EXPECT_EQ(s1.settle.steps, r.steps);
  EXPECT_TRUE(same_bits(s1.store.x, s2.store.x));
  EXPECT_TRUE(same_bits(s1.store.y, s2.store.y));
  EXPECT_TRUE(same_bits(s1.store.vx, s2.store.vx));
  EXPECT_TRUE(same_bits(s1.store.omega, s2.store.omega));
}

TEST(SceneBuilder, TimeLimitFailureNamesTheKeys) {
  Config c = tiny_silo();
  c.initial.settle_time_limit = 0.5;
  try {
    make_initial_state(c);
    FAIL() << "expected a SettleError";
  } catch (const SettleError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("initial.settle_time_limit"), std::string::npos) << m;
    EXPECT_NE(m.find("initial.ke_threshold"), std::string::npos) << m;
    EXPECT_NE(m.find("0.5"), std::string::npos) << m;
  }
}

TEST(SceneBuilder, LammpsDataStateAndParams) {
  Config c = reference_geometry();
  c.initial.source = InitialSource::kLammpsData;
  c.initial.data_file = test::data_path("settled_w40_mu0.1.data");
  c.recirculation.enabled = false;
  const InitialState st = make_initial_state(c);
  EXPECT_FALSE(st.settle.ran);
  EXPECT_EQ(st.store.size(), 7162u);
  EXPECT_EQ(st.store.mobile_count(), 6384u);
  EXPECT_EQ(st.domain.y_hi, 135.0);
  EXPECT_EQ(st.domain.x_hi, 90.0);
  const SimParams p = sim_params(c, st.domain);
  ASSERT_EQ(p.scene.orifices.size(), 2u);
  EXPECT_EQ(p.scene.orifices[0].centre, 25.0);
  EXPECT_EQ(p.scene.orifices[1].centre, 65.0);
  EXPECT_EQ(p.scene.width, 90.0);
  EXPECT_FALSE(p.recirculation.enabled);

  // A relative data_file is taken from the config file's folder.
  c.source_path = "/some/where/configs/x.toml";
  c.initial.data_file = "../data/s.data";
  EXPECT_EQ(data_file_path(c), "/some/where/data/s.data");
}

}  // namespace
}  // namespace silodem
