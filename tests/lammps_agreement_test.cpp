#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace silodem {
namespace {

// Tolerances from the issue: 1e-10 d in position, 1e-7 in velocity and spin. The reference
// README shows two correct codes differ by ~1e-12 d and ~1e-9 d/tau at step 2000 (round-off
// grown chaotically), while a model error shows up as 1e-6 or more, so these bounds separate
// the two by two orders of magnitude on each side.
constexpr double kPosTol = 1e-10;
constexpr double kVelTol = 1e-7;

void run_reference(ResortPolicy policy) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  const auto frames = read_lammps_dump(test::data_path("trace_w40_mu0.1_N2000.dump"));
  ASSERT_EQ(frames.size(), 3u);
  SimParams p = test::reference_params(d);
  p.neighbor.resort = policy;
  Simulation sim(p, test::store_from(d));
  sim.setup();
  for (const auto& f : frames) {
    while (sim.step_count() < f.step) sim.step();
    const test::FrameDeviation dev = test::deviation_from(sim.store(), f);
    EXPECT_EQ(dev.matched, f.atoms.size()) << "grains missing at step " << f.step;
    std::printf("step %lld: max |dx| %.3e  |dv| %.3e  |dw| %.3e\n",
                static_cast<long long>(f.step), dev.pos, dev.vel, dev.spin);
    EXPECT_LT(dev.pos, kPosTol) << "at step " << f.step;
    EXPECT_LT(dev.vel, kVelTol) << "at step " << f.step;
    EXPECT_LT(dev.spin, kVelTol) << "at step " << f.step;
  }
}

TEST(LammpsAgreement, SettledW40Mu01TwoThousandSteps) { run_reference(ResortPolicy::kOnRebuild); }

TEST(LammpsAgreement, ResortEveryStepMatchesToo) { run_reference(ResortPolicy::kEveryStep); }

TEST(LammpsAgreement, NeverResortMatchesToo) { run_reference(ResortPolicy::kNever); }

}  // namespace
}  // namespace silodem
