// An unstable run (a non-finite position) must stop with an error that names the particle,
// also on the threaded path, where an exception may not cross the OpenMP region by itself.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "test_support.hpp"

namespace silodem {
namespace {

void expect_named_instability(int threads) {
  omp_set_num_threads(threads);
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  SimParams p = test::reference_params(d);
  p.neighbor.parallel_min_particles = 0;  // the threaded step even at one thread
  Simulation sim(p, test::store_from(d));
  sim.setup();
  for (int k = 0; k < 5; ++k) sim.step();
  // A grain in the middle of the pile: its NaN velocity reaches its position at the next drift.
  ParticleStore& s = sim.mutable_store();
  std::size_t victim = 0;
  while (s.frozen[victim] || s.y[victim] < 20.0) ++victim;
  const ParticleId id = s.id[victim];
  s.vx[victim] = std::numeric_limits<double>::quiet_NaN();
  try {
    sim.step();
    FAIL() << "a NaN velocity went unnoticed at " << threads << " threads";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("became unstable"), std::string::npos) << what;
    EXPECT_NE(what.find("particle id " + std::to_string(id)), std::string::npos) << what;
  }
}

TEST(UnstableRun, NaNIsReportedByParticleOnOneThread) { expect_named_instability(1); }

TEST(UnstableRun, NaNIsReportedByParticleOnTwoThreads) { expect_named_instability(2); }

}  // namespace
}  // namespace silodem
