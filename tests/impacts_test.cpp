#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_support.hpp"

namespace silodem {
namespace {

// Same bounds as the LAMMPS agreement test: two correct codes differ by round-off (~1e-12 d,
// ~1e-9 d/tau after thousands of steps), a model error (damping mass, rolling term, sign) by
// 1e-6 or more; these bounds sit two orders of magnitude from each.
constexpr double kPosTol = 1e-10;
constexpr double kVelTol = 1e-7;

/// impacts.in: no gravity, no floor, walls at x = 0 and 10, mu = 0.3. The data box is
/// [0, 10]^2 with y periodic in LAMMPS; no grain comes near y = 0 or 10 in 4000 steps, so
/// the periodicity never acts and a plain grid over the box is equivalent.
SimParams impacts_params(const LammpsData& d) {
  SimParams p;
  p.contact.mu = 0.3;
  p.scene.width = 10.0;
  p.scene.walls = true;
  p.scene.gravity = false;
  p.scene.floor = false;
  p.scene.orifices.clear();
  p.domain = {d.xlo, d.xhi, d.ylo, d.yhi};
  // Grains sit below the (unused) floor line y = 5: recirculation must not touch them.
  p.recirculation.enabled = false;
  return p;
}

TEST(Impacts, MatchesLammpsEveryHundredSteps) {
  const LammpsData d = read_lammps_data(test::data_path("impacts.data"), 2);
  ASSERT_EQ(d.atoms.size(), 3u);
  const auto frames = read_lammps_dump(test::data_path("impacts.dump"));
  ASSERT_EQ(frames.size(), 41u);  // steps 0, 100, ..., 4000
  Simulation sim(impacts_params(d), test::store_from(d));
  sim.setup();
  test::FrameDeviation worst;
  for (const auto& f : frames) {
    while (sim.step_count() < f.step) sim.step();
    const test::FrameDeviation dev = test::deviation_from(sim.store(), f);
    ASSERT_EQ(dev.matched, 3u) << "at step " << f.step;
    EXPECT_LT(dev.pos, kPosTol) << "position at step " << f.step;
    EXPECT_LT(dev.vel, kVelTol) << "velocity at step " << f.step;
    EXPECT_LT(dev.spin, kVelTol) << "spin at step " << f.step;
    worst.pos = std::max(worst.pos, dev.pos);
    worst.vel = std::max(worst.vel, dev.vel);
    worst.spin = std::max(worst.spin, dev.spin);
  }
  std::printf("impacts, worst over 41 frames: |dx| %.3e  |dv| %.3e  |dw| %.3e\n", worst.pos,
              worst.vel, worst.spin);
}

/// The trace must actually exercise what it is meant to: the grain-grain pair and the wall
/// grain are in contact during the run (their velocities change), so a match is not vacuous.
TEST(Impacts, ReferenceContainsBothImpacts) {
  const auto frames = read_lammps_dump(test::data_path("impacts.dump"));
  ASSERT_FALSE(frames.empty());
  const auto& first = frames.front().atoms;
  const auto& last = frames.back().atoms;
  for (ParticleId id : {1, 2, 3}) {
    // A change far above the velocity tolerance: the grain collided.
    EXPECT_GT(std::abs(last.at(id)[2] - first.at(id)[2]), 1e3 * kVelTol) << "grain " << id;
    EXPECT_GT(std::abs(last.at(id)[4] - first.at(id)[4]), 1e3 * kVelTol) << "grain " << id;
  }
}

}  // namespace
}  // namespace silodem
