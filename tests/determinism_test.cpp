// Determinism contract: the same binary, config and seed give bit-identical states for any
// thread count. Each registered ctest case (registered_tests.cmake) sets SILODEM_TEST_THREADS
// and compares a run at that thread count with a run at 1 thread from the same flowing state.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "config.hpp"
#include "lammps_io.hpp"
#include "scene_builder.hpp"
#include "state_hash.hpp"

namespace silodem {
namespace {

/// A small two-orifice silo that flows and recirculates within a few thousand steps: soft
/// grains (kn 5e4, t_c/dt = 28) allow dt = 2e-4 so that 6000 steps cover 1.2 tau of flow.
Config flowing_config(FloorModel floor = FloorModel::kParticles) {
  Config c;
  c.floor.model = floor;
  c.name = "determinism";
  c.seed = 7;
  c.silo.width = 28.0;
  c.silo.fill_height = 10.0;
  c.silo.small_centre = 7.0;
  c.silo.small_width = 3.0;
  c.silo.distance = 10.0;
  c.silo.large_width = 8.0;
  c.contact.kn = 5.0e4;
  c.contact.kt = 2.0 / 7.0 * 5.0e4;
  c.contact.mu = 0.3;
  c.contact.dt = 2.0e-4;
  c.initial.ke_threshold = 1e-4;  // a loosely settled start is enough for this test
  c.neighbor.parallel_min_particles = 0;  // small scene: force the threaded path under test
  validate_config(c);
  return c;
}

/// The state after 1.5 tau of flow from the settled fill, shared by every run of this process
/// (one per floor model).
const InitialState& flowing_start(FloorModel floor = FloorModel::kParticles) {
  const auto make = [](FloorModel f) {
    const Config c = flowing_config(f);
    InitialState st = make_initial_state(c);
    Simulation sim(sim_params(c, st.domain), std::move(st.store));
    sim.setup();
    for (int k = 0; k < 7500; ++k) sim.step();
    st.store = sim.store();
    return st;
  };
  if (floor == FloorModel::kAnalytic) {
    static const InitialState analytic = make(FloorModel::kAnalytic);
    return analytic;
  }
  static const InitialState particles = make(FloorModel::kParticles);
  return particles;
}

struct RunResult {
  std::uint64_t hash = 0;
  std::string dumps;
  long exits = 0;
  std::int64_t rebuilds = 0;
  std::int64_t fused_steps = 0;
  std::int64_t refilters = 0;
  long steps_in_regions = 0;  // steps taken by Simulation::run_fused
  std::int64_t drifts_ahead = 0;
};

/// The steps after which a run reads the state (dumps); the others may drift ahead.
constexpr Step kDumpEvery = 1000;

/// one_region: step as RunDriver does (runs of fused steps in one parallel region, the
/// per-step records between them on one thread), else step() by step(). ahead (one region
/// only): the records say they read the state only every kDumpEvery steps, so the steps
/// between apply the next one's kick-drift ahead.
RunResult run_with_threads(int threads, int steps, bool fused = true, int block_h = 0,
                           FloorModel floor = FloorModel::kParticles, bool one_region = false,
                           double near_skin = NeighborParams{}.near_skin, bool ahead = false) {
  omp_set_num_threads(threads);
  const Config c = flowing_config(floor);
  const InitialState& st = flowing_start(floor);
  SimParams params = sim_params(c, st.domain);
  params.neighbor.fused_step = fused;
  params.neighbor.block_h = block_h;
  params.neighbor.near_skin = near_skin;
  Simulation sim(params, st.store);
  sim.setup();
  RunResult r;
  std::ostringstream dumps;
  // After every step; reading the state completes the deferred half-kick, inside the region
  // too.
  const auto record = [&] {
    r.exits += static_cast<long>(sim.exits().size());
    if (sim.step_count() % kDumpEvery == 0)
      write_lammps_dump_frame(dumps, sim.store(), sim.step_count(), 0, c.silo.width, 0, 40, true);
    return true;
  };
  const Step end = sim.step_count() + steps;
  while (sim.step_count() < end) {
    const Simulation::StateReads reads = [](Step s) { return s % kDumpEvery == 0; };
    const Step done =
        one_region ? sim.run_fused(end - sim.step_count(), record, ahead ? reads : nullptr) : 0;
    r.steps_in_regions += done;
    if (done == 0) {
      sim.step();
      record();
    }
  }
  r.hash = state_hash(sim.store(), sim.list(), sim.step_count());
  r.dumps = dumps.str();
  r.rebuilds = sim.rebuilds();
  r.fused_steps = sim.fused_steps();
  r.refilters = sim.refilters();
  r.drifts_ahead = sim.drifts_ahead();
  return r;
}

int threads_under_test() {
  const char* v = std::getenv("SILODEM_TEST_THREADS");
  return v ? std::atoi(v) : 2;
}

/// Two runs of the same steps gave the same bits: hash, dumps, exits and rebuilds.
void expect_same_run(const RunResult& a, const RunResult& b, int threads) {
  EXPECT_EQ(hash_hex(a.hash), hash_hex(b.hash)) << "threads=" << threads;
  EXPECT_TRUE(a.dumps == b.dumps) << "dumps differ at threads=" << threads;
  EXPECT_EQ(a.exits, b.exits);
  EXPECT_EQ(a.rebuilds, b.rebuilds);
}

/// A set-up simulation of the flowing start, on the thread count under test.
Simulation started_simulation() {
  omp_set_num_threads(threads_under_test());
  const Config c = flowing_config();
  const InitialState& st = flowing_start();
  Simulation sim(sim_params(c, st.domain), st.store);
  sim.setup();
  return sim;
}

TEST(Determinism, SameBitsAtAnyThreadCount) {
  const int n = threads_under_test();
  const RunResult one = run_with_threads(1, 6000);
  const RunResult many = run_with_threads(n, 6000);
  // The scene must exercise flow, recirculation and rebuilds, or the test proves little.
  EXPECT_GE(one.exits, 10) << "no flow: the test scene does not exercise recirculation";
  EXPECT_GT(one.rebuilds, 3);
  expect_same_run(one, many, n);
}

// The fused step (one sweep over the blocks) sums every force in the colour order's
// sequence and predicts the rebuild decision exactly, so it must give the bits of the
// phase-by-phase step, across rebuilds, exits and recirculation.
TEST(Determinism, FusedStepSameBitsAsPhaseByPhase) {
  const int n = threads_under_test();
  const RunResult fused = run_with_threads(n, 6000, true);
  const RunResult phased = run_with_threads(n, 6000, false);
  EXPECT_EQ(phased.fused_steps, 0);
  // Most steps need no rebuild and see no exit: most must have been fused.
  EXPECT_GT(fused.fused_steps, 6000 / 2) << "the fused path was hardly taken";
  EXPECT_GT(fused.rebuilds, 3);
  expect_same_run(fused, phased, n);
}

// Runs of fused steps in one parallel region (as a run's driver steps) with the state read
// between steps on one thread: the same bits as step() by step(), exits and rebuilds between
// the runs included.
TEST(Determinism, FusedStepsInOneRegionSameBitsAsStepByStep) {
  const int n = threads_under_test();
  const RunResult region = run_with_threads(n, 6000, true, 0, FloorModel::kParticles, true);
  const RunResult stepwise = run_with_threads(n, 6000, true, 0, FloorModel::kParticles, false);
  EXPECT_EQ(stepwise.steps_in_regions, 0);
  EXPECT_GT(region.steps_in_regions, 6000 / 2) << "the one-region path was hardly taken";
  EXPECT_EQ(region.fused_steps, stepwise.fused_steps);
  expect_same_run(region, stepwise, n);
}

// A step after which nobody reads the state applies the next step's kick-drift to each
// block as the sweep finishes it (the same arithmetic, earlier): the bits of step() by
// step(), across exits, recirculation, refilters and rebuilds, at any thread count.
TEST(Determinism, DriftAheadSameBitsAsStepByStep) {
  const int n = threads_under_test();
  const RunResult ahead = run_with_threads(n, 6000, true, 0, FloorModel::kParticles, true,
                                           NeighborParams{}.near_skin, /*ahead=*/true);
  const RunResult stepwise = run_with_threads(1, 6000, true, 0, FloorModel::kParticles, false);
  EXPECT_EQ(stepwise.drifts_ahead, 0);
  // Most steps are fused and see no exit: most must have drifted ahead.
  EXPECT_GT(ahead.drifts_ahead, 6000 / 2) << "the drift ahead was hardly taken";
  EXPECT_GT(ahead.rebuilds, 3);
  EXPECT_GT(ahead.refilters, ahead.rebuilds);
  expect_same_run(ahead, stepwise, n);
}

// The state is whole after every step the reads name and half a step on after the others;
// a stop asked for after one of those takes one more step, so the state is whole on return,
// with the bits of stepping that far.
TEST(Determinism, DriftAheadStopsOnAWholeState) {
  Simulation sim = started_simulation();
  const Step start = sim.step_count();
  long calls = 0, whole_when_read = 0, whole_otherwise = 0;
  const auto reads = [&](Step s) { return (s - start) % 10 == 0; };
  const auto after = [&] {
    ++calls;
    (reads(sim.step_count()) ? whole_when_read : whole_otherwise) += sim.state_whole() ? 1 : 0;
    return calls != 123;
  };
  // 123 is no multiple of 10: the stop comes half a step on.
  EXPECT_EQ(sim.advance(500, after, reads), 124);
  EXPECT_EQ(calls, 124);
  EXPECT_TRUE(sim.state_whole());
  EXPECT_EQ(whole_when_read, 12);
  EXPECT_GT(sim.drifts_ahead(), 50);
  // Some steps (exits, the last one before a rebuild) end whole anyway, most do not.
  EXPECT_LT(whole_otherwise, 124 - 12 - 50);
  Simulation ref = started_simulation();
  for (int k = 0; k < 124; ++k) ref.step();
  EXPECT_EQ(hash_hex(state_hash(sim.store(), sim.list(), sim.step_count())),
            hash_hex(state_hash(ref.store(), ref.list(), ref.step_count())));
}

// Reading the store half a step on is a caller's error (its reads said nobody would): it
// throws, from inside the step's parallel region, instead of handing out a mixed state.
TEST(Determinism, ReadingTheStoreHalfAStepOnThrows) {
  Simulation sim = started_simulation();
  const auto nobody = [](Step) { return false; };
  EXPECT_THROW(sim.advance(200, [&] { return sim.store().size() > 0; }, nobody), std::logic_error);
}

// The pair pass tests only the near list (entries within near_skin of touching, filtered
// again whenever the grains may have moved near_skin / 2): the others cannot touch in
// between, so the contacts, their order and the bits are those of testing every entry, across
// refilters, rebuilds, exits and recirculation.
TEST(Determinism, NearListSameBitsAsTestingEveryEntry) {
  const int n = threads_under_test();
  const RunResult near = run_with_threads(n, 6000, true, 0, FloorModel::kParticles, true);
  const RunResult every =
      run_with_threads(n, 6000, true, 0, FloorModel::kParticles, true, /*near_skin=*/0.0);
  EXPECT_EQ(every.refilters, 0);
  // At least one refilter per rebuild interval, or the test proves little.
  EXPECT_GT(near.refilters, near.rebuilds) << "the near list was hardly filtered again";
  expect_same_run(near, every, n);
  std::printf("near list: %lld refilters and %lld rebuilds in 6000 steps, %ld exits\n",
              static_cast<long long>(near.refilters), static_cast<long long>(near.rebuilds),
              near.exits);
}

// advance(n, f) calls f after every step, fused or not, and stops after the step at which f
// returns false.
TEST(Determinism, AdvanceCallsAfterEveryStepAndStopsWhenAsked) {
  Simulation sim = started_simulation();
  long calls = 0;
  Step last_seen = -1;
  const auto count = [&](long stop_at) {
    return [&, stop_at] {
      ++calls;
      // Each call sees a new step.
      EXPECT_EQ(sim.step_count(), last_seen + 1);
      last_seen = sim.step_count();
      return calls != stop_at;
    };
  };
  last_seen = sim.step_count();
  EXPECT_EQ(sim.advance(2000, count(-1)), 2000);
  EXPECT_EQ(calls, 2000);
  EXPECT_GT(sim.fused_steps(), 1000) << "the runs of fused steps were hardly taken";
  calls = 0;
  EXPECT_EQ(sim.advance(500, count(123)), 123);
  EXPECT_EQ(calls, 123);
  EXPECT_EQ(sim.step_count(), 2123);
}

// Blocks shorter than the silo (6 colours) have neighbours above and below, which the
// sweep's order does not know: such runs must still give the phase-by-phase bits.
TEST(Determinism, ShortBlocksSameBitsWithAndWithoutFusion) {
  const int n = threads_under_test();
  const RunResult fused = run_with_threads(n, 2000, true, 4);
  const RunResult phased = run_with_threads(n, 2000, false, 4);
  expect_same_run(fused, phased, n);
}

// The analytic floor's forces are added block by block in the fused step (its candidates of
// each finished block), after all the pairs of those grains, as phase by phase.
TEST(Determinism, FusedStepSameBitsWithAnalyticFloor) {
  const int n = threads_under_test();
  const RunResult fused = run_with_threads(n, 2000, true, 0, FloorModel::kAnalytic);
  const RunResult phased = run_with_threads(n, 2000, false, 0, FloorModel::kAnalytic);
  EXPECT_GT(fused.fused_steps, 2000 / 2) << "the fused path was hardly taken";
  expect_same_run(fused, phased, n);
}

TEST(Determinism, SameRunTwiceSameHash) {
  const int n = threads_under_test();
  const RunResult a = run_with_threads(n, 2000);
  const RunResult b = run_with_threads(n, 2000);
  expect_same_run(a, b, n);
}

}  // namespace
}  // namespace silodem
