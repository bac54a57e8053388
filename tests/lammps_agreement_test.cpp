#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace silodem {
namespace {

struct Deviation {
  double pos = 0, vel = 0, spin = 0;
};

Deviation compare(const Simulation& sim, const DumpFrame& f) {
  Deviation d;
  const auto& s = sim.store();
  std::size_t seen = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.frozen[i]) continue;
    const auto it = f.atoms.find(s.id[i]);
    EXPECT_NE(it, f.atoms.end()) << "grain " << s.id[i] << " missing from the reference frame";
    if (it == f.atoms.end()) continue;
    const auto& r = it->second;
    d.pos = std::max({d.pos, std::abs(s.x[i] - r[0]), std::abs(s.y[i] - r[1])});
    d.vel = std::max({d.vel, std::abs(s.vx[i] - r[2]), std::abs(s.vy[i] - r[3])});
    d.spin = std::max(d.spin, std::abs(s.omega[i] - r[4]));
    ++seen;
  }
  EXPECT_EQ(seen, f.atoms.size());
  return d;
}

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
    const Deviation dev = compare(sim, f);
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
