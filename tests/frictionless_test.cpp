// mu = 0 skips the tangential law (no spin gathers, no history, no torque). Checked twice:
// the skipped law gives the full law's force bits contact by contact, and a whole run at
// mu = 0 agrees with the real LAMMPS (`lmp`, run here on the shared reference scene).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "counter_rng.hpp"
#include "hooke_history.hpp"
#include "process_support.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

/// Random contacts: overlaps up to 5 % of the radius sum (a packing's are ~1e-3), velocities
/// and spins of order 1, histories from none to past the Coulomb limit of mu = 0.1.
template <bool UpdateHistory>
void compare_laws_on_random_contacts() {
  HookeParams p;
  p.mu = 0.0;
  const CounterRng rng(20261215, RngStream::kInsertionJitter);
  int sliding_before = 0;
  for (std::uint64_t n = 0; n < 20000; ++n) {
    auto u = [&](int k) { return rng.uniform(n, k); };
    const double radsum = 0.85 + 0.3 * u(0) + 0.85 + 0.3 * u(1);
    const double angle = 2.0 * M_PI * u(2);
    const double r = radsum * (1.0 - 0.05 * u(3));
    const double dx = r * std::cos(angle), dy = r * std::sin(angle);
    const double vrx = 2.0 * u(4) - 1.0, vry = 2.0 * u(5) - 1.0, wsum = 4.0 * u(6) - 2.0;
    const double meff = 0.2 + 0.5 * u(7);
    const double h = n % 4 == 0 ? 0.0 : 1e-3 * u(8);
    const double hx0 = h * std::cos(3.0 * angle), hy0 = h * std::sin(3.0 * angle);
    double fhx = hx0, fhy = hy0, shx = hx0, shy = hy0;
    const ContactResult full = hooke_history_contact<UpdateHistory, true>(
        p, dx, dy, dx * dx + dy * dy, radsum, vrx, vry, wsum, meff, fhx, fhy);
    const ContactResult skip = hooke_history_contact<UpdateHistory, false>(
        p, dx, dy, dx * dx + dy * dy, radsum, vrx, vry, wsum, meff, shx, shy);
    // Exactly equal, not close: the full law adds a tangential force of +-0 at mu = 0.
    ASSERT_EQ(full.fx, skip.fx) << "contact " << n;
    ASSERT_EQ(full.fy, skip.fy) << "contact " << n;
    ASSERT_EQ(full.tor, 0.0) << "contact " << n;
    ASSERT_EQ(skip.tor, 0.0) << "contact " << n;
    // The skipped law leaves the history alone (it has no effect at mu = 0).
    ASSERT_EQ(shx, hx0);
    ASSERT_EQ(shy, hy0);
    sliding_before += (fhx != hx0 || fhy != hy0) ? 1 : 0;
  }
  // The full law did rewrite the histories: the two paths really differ in what they compute.
  EXPECT_GT(sliding_before, 10000);
}

TEST(Frictionless, SkippedTangentialLawGivesTheFullLawsForces) {
  compare_laws_on_random_contacts<true>();
}

TEST(Frictionless, SkippedTangentialLawGivesTheFullLawsForcesAtSetup) {
  compare_laws_on_random_contacts<false>();
}

/// Runs LAMMPS's silo_trace.in at mu = 0 for `steps` steps; returns its dump.
std::vector<DumpFrame> lammps_trace_mu0(const test::TempFolder& dir, int steps) {
  if (std::system("command -v lmp > /dev/null 2>&1") != 0)
    ADD_FAILURE() << "lmp (Debian package lammps) not found: tools/install_deps.sh installs it";
  const std::string out = (dir.path() / "trace").string();
  const std::string cmd = "cd '" + dir.path().string() + "' && lmp -in '" +
                          test::data_path("silo_trace.in") + "' -var in '" +
                          test::data_path("settled_w40_mu0.1.data") + "' -var mu 0 -var N " +
                          std::to_string(steps) + " -var every " + std::to_string(steps) +
                          " -var out '" + out + "' -log none > lammps.out 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << "\n" << test::read_file_text(dir.path() / "lammps.out");
  return read_lammps_dump(out + ".dump");
}

TEST(Frictionless, WholeRunAgreesWithLammpsAtMuZero) {
  constexpr int kSteps = 1000;
  const test::TempFolder dir("frictionless_lammps");
  const auto frames = lammps_trace_mu0(dir, kSteps);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(frames[1].step, kSteps);
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  Simulation sim(test::reference_params(d, 0.0), test::store_from(d));
  sim.setup();
  while (sim.step_count() < kSteps) sim.step();
  const test::FrameDeviation dev = test::deviation_from(sim.store(), frames[1]);
  std::printf("mu = 0, step %d: max |dx| %.3e  |dv| %.3e  |dw| %.3e\n", kSteps, dev.pos, dev.vel,
              dev.spin);
  EXPECT_EQ(dev.matched, frames[1].atoms.size());
  // The agreement test's bounds (lammps_agreement_test.cpp): round-off grown over 1000 steps
  // stays below 1e-12 d and 1e-9 d/tau, a model error shows as 1e-6 or more.
  EXPECT_LT(dev.pos, 1e-10);
  EXPECT_LT(dev.vel, 1e-7);
  // Without torques the spins keep their initial values, in LAMMPS as here.
  EXPECT_LT(dev.spin, 1e-7);
}

}  // namespace
}  // namespace silodem
