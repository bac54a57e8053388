#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "test_support.hpp"

namespace silodem {
namespace {

constexpr double kWidth = 30.0;
constexpr double kFloorY = 5.0;

/// A small two-orifice silo (D = 4 at x = 9, D = 8 at x = 21), frozen 0.1 d floor with gaps,
/// mu = 0.1, recirculation on with its defaults.
SimParams silo_params() {
  SimParams p;
  p.contact.mu = 0.1;
  p.scene.width = kWidth;
  p.scene.walls = true;
  p.scene.gravity = true;
  p.scene.floor = true;
  p.scene.floor_model = FloorModel::kParticles;
  p.scene.floor_y = kFloorY;
  p.scene.orifices = {{9.0, 4.0}, {21.0, 8.0}};
  p.domain = {0.0, kWidth, 0.0, 40.0};
  p.recirculation = RecirculationParams{};
  return p;
}

/// Grains on a loose hex lattice (spacing 1.2 > 1.15, so no initial overlap) falling at 3 d/tau
/// onto the floor, then the floor particles (x = k 0.1 outside the orifices, as LAMMPS's lattice).
ParticleStore silo_store(const SimParams& p, std::size_t* grains) {
  ParticleStore s;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> diam(0.85, 1.15);
  ParticleId id = 0;
  const double y0 = p.scene.floor_surface() + 0.65;
  for (int row = 0; row < 14; ++row)
    for (double x = 0.7 + 0.6 * (row % 2); x < kWidth - 0.65; x += 1.2)
      s.add({.id = id++, .x = x, .y = y0 + 1.2 * row, .vy = -3.0, .radius = 0.5 * diam(rng)});
  *grains = s.size();
  const double d = p.scene.floor_particle_diameter;
  for (long k = 0; static_cast<double>(k) * d < kWidth; ++k) {
    const double x = static_cast<double>(k) * d;
    const bool gap = std::any_of(p.scene.orifices.begin(), p.scene.orifices.end(),
                                 [x](const Orifice& o) { return std::abs(x - o.centre) <= 0.5 * o.width; });
    if (!gap) s.add({.id = id++, .x = x, .y = kFloorY, .radius = 0.5 * d, .frozen = true});
  }
  return s;
}

// A reinserted grain is placed with no overlap at all (the rule raises it until it overlaps
// nothing); 1e-3 d is far above round-off and far below the 0.1-1 d overlap of a misplaced grain.
constexpr double kOverlapTol = 1e-3;
// In one step a grain moves at most v dt ~ 5 d/tau * 2.5e-5 = 1.25e-4 d: a reinserted grain's
// x must match its pre-step x (clamped to the walls) to that, bounded here by 1e-3 d.
constexpr double kSameXTol = 1e-3;
// The height rule is a few additions of O(30) numbers: round-off ~1e-14, bounded by 1e-9.
constexpr double kHeightTol = 1e-9;

TEST(Recirculation, GrainCountConstantAndReinsertedGrainsDoNotOverlap) {
  const auto t0 = std::chrono::steady_clock::now();
  const SimParams p = silo_params();
  std::size_t n_grains = 0;
  Simulation sim(p, silo_store(p, &n_grains));
  sim.setup();
  const std::size_t n_total = sim.store().size(), n_mobile = sim.store().mobile_count();
  ASSERT_EQ(n_mobile, n_grains);
  const double lift = p.recirculation.lift;

  constexpr int kWantExits = 30;
  constexpr long kMaxSteps = 400000;  // 10 tau: a safety cap, never reached when flowing
  int exits = 0, reinsertions = 0, steps_with_reinsertions = 0;
  int exits_by_orifice[2] = {0, 0};
  double worst_overlap = -1e300;
  std::set<ParticleId> exited_not_back;
  std::vector<double> x_prev(static_cast<std::size_t>(sim.store().max_id() + 1)),
      y_prev(x_prev.size());
  long n = 0;
  for (; n < kMaxSteps && (exits < kWantExits || reinsertions < kWantExits); ++n) {
    {
      const ParticleStore& s = sim.store();
      for (std::size_t i = 0; i < s.size(); ++i) {
        x_prev[s.id[i]] = s.x[i];
        y_prev[s.id[i]] = s.y[i];
      }
    }
    sim.step();
    // Fetched after the step: store() completes the step (its deferred second half-kick).
    const ParticleStore& s = sim.store();
    // The grain count never changes.
    ASSERT_EQ(s.size(), n_total) << "step " << sim.step_count();
    ASSERT_EQ(s.mobile_count(), n_mobile) << "step " << sim.step_count();
    for (const ExitEvent& e : sim.exits()) {
      ++exits;
      ASSERT_GE(e.orifice, 0);
      ASSERT_LT(e.orifice, 2);
      ++exits_by_orifice[e.orifice];
      EXPECT_TRUE(exited_not_back.insert(e.id).second) << "grain " << e.id << " exited twice";
    }
    // Reinserted grains: a jump up by more than a grain diameter in one step.
    std::vector<Index> placed;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!s.frozen[i] && s.y[i] - y_prev[s.id[i]] > 1.0) placed.push_back(static_cast<Index>(i));
    if (placed.empty()) continue;
    ++steps_with_reinsertions;
    std::set<Index> placed_now(placed.begin(), placed.end());
    // Brute force, from the positions the step's force pass saw: the grains put back were
    // still below the floor then.
    const auto touches_something = [&](std::size_t k) {
      for (std::size_t m = 0; m < s.size(); ++m) {
        if (m == k) continue;
        const bool moved = placed_now.count(static_cast<Index>(m)) > 0;
        const double xm = moved ? x_prev[s.id[m]] : s.x[m], ym = moved ? y_prev[s.id[m]] : s.y[m];
        const double dx = s.x[k] - xm, dy = s.y[k] - ym, c = s.radius[k] + s.radius[m];
        if (dx * dx + dy * dy < c * c) return true;
      }
      return false;
    };
    for (const Index i : placed) {
      ++reinsertions;
      const ParticleId id = s.id[i];
      const double R = s.radius[i];
      EXPECT_EQ(exited_not_back.erase(id), 1u) << "grain " << id << " reinserted without an exit";
      EXPECT_LT(y_prev[id], kFloorY) << "grain " << id << " reinserted from above the floor";
      // Same horizontal position (kept R from the walls), at rest, history cleared.
      EXPECT_NEAR(s.x[i], std::clamp(x_prev[id], R, kWidth - R), kSameXTol) << "grain " << id;
      EXPECT_EQ(s.vx[i], 0.0);
      EXPECT_EQ(s.vy[i], 0.0);
      EXPECT_EQ(s.omega[i], 0.0);
      EXPECT_EQ(s.exited[i], 0);
      for (std::size_t k = 0; k < s.size(); ++k) {
        if (static_cast<Index>(k) == i) continue;
        const double dx = s.x[i] - s.x[k], dy = s.y[i] - s.y[k];
        const double overlap = R + s.radius[k] - std::sqrt(dx * dx + dy * dy);
        worst_overlap = std::max(worst_overlap, overlap);
        EXPECT_LT(overlap, kOverlapTol)
            << "reinserted grain " << id << " overlaps id " << s.id[k] << " by " << overlap
            << " at step " << sim.step_count();
        // Above the local free surface: its bottom at least `lift` above the top of every
        // grain of the pile in its column (touching a particle, or a grain put back this
        // step where it was before), except grains reinserted in the same step.
        if (!s.frozen[k] && !placed_now.count(static_cast<Index>(k)) &&
            std::abs(s.x[k] - s.x[i]) < R + s.radius[k] && touches_something(k)) {
          EXPECT_GE(s.y[i] - R, s.y[k] + s.radius[k] + lift - kHeightTol)
              << "grain " << id << " reinserted below the free surface at step "
              << sim.step_count();
        }
      }
    }
    if (HasFailure()) break;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%ld steps (%.2f tau, %.1f s): %d exits (D4: %d, D8: %d), %d reinsertions in %d "
              "steps, worst overlap of a reinserted grain %.3g d (negative: a gap)\n",
              n, n * p.contact.dt, seconds, exits, exits_by_orifice[0], exits_by_orifice[1],
              reinsertions, steps_with_reinsertions, worst_overlap);
  EXPECT_GE(exits, kWantExits);
  EXPECT_GE(reinsertions, kWantExits);
}

}  // namespace
}  // namespace silodem

namespace silodem {
namespace {

// Poured grains must land on the pile, not on grains still falling from earlier pours: once
// that went wrong, each grain poured into a column was put above the one before it, and in
// 4 tau the mean grain height of this silo rose by 5 d (20 d in 8 tau) while the silo emptied
// into the air. With the pile's surface, only the grains in transit move the mean: at most
// ~80 of 336 (27 grains/tau leave at first, ~3 tau from the orifice back to the pile), poured
// ~10 d above the mean height: 80 * 10 / 336 = 2.4 d at most: bound 3 d.
TEST(Recirculation, FillHeightStaysConstant) {
  const SimParams p = silo_params();
  std::size_t n_grains = 0;
  Simulation sim(p, silo_store(p, &n_grains));
  sim.setup();
  const auto mean_height = [&] {
    const ParticleStore& s = sim.store();
    double sum = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!s.frozen[i]) sum += s.y[i];
    return sum / static_cast<double>(n_grains);
  };
  // The fill settles first (it starts on a loose lattice falling at 3 d/tau).
  constexpr long kSettle = 40000, kSteps = 160000, kEvery = 4000;
  while (sim.step_count() < kSettle) sim.step();
  const double start = mean_height();
  double highest = start;
  while (sim.step_count() < kSettle + kSteps) {
    sim.step();
    if (sim.step_count() % kEvery == 0) highest = std::max(highest, mean_height());
  }
  std::printf("mean grain height %.2f d after settling, at most %.2f d over the next 4 tau\n",
              start, highest);
  EXPECT_LT(highest - start, 3.0);
}

}  // namespace
}  // namespace silodem
