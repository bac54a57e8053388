#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "test_support.hpp"

namespace silodem {
namespace {

using Pair = std::pair<ParticleId, ParticleId>;
using Hist = std::array<double, 2>;

/// Bitwise equality, except that +0 and -0 count as equal (a zero history negated for the
/// other side of the pair is -0; both mean "no history").
bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) ||
         (a == 0.0 && b == 0.0);
}
bool same_bits(const Hist& a, const Hist& b) {
  return same_bits(a[0], b[0]) && same_bits(a[1], b[1]);
}

/// Every listed pair's history, keyed by (smaller id, larger id) and seen from the smaller id.
std::map<Pair, Hist> histories_by_id(const ParticleStore& s, const NeighborList& list) {
  std::map<Pair, Hist> h;
  for (std::size_t row = 0; row < list.num_rows(); ++row) {
    const ParticleId a = s.id[list.owner[row]];
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
      const ParticleId b = s.id[list.partner[k]];
      h[a < b ? Pair{a, b} : Pair{b, a}] =
          a < b ? Hist{list.hist_x[k], list.hist_y[k]} : Hist{-list.hist_x[k], -list.hist_y[k]};
    }
  }
  return h;
}

/// Owner id of every listed pair.
std::map<Pair, ParticleId> owners_by_id(const ParticleStore& s, const NeighborList& list) {
  std::map<Pair, ParticleId> o;
  for (std::size_t row = 0; row < list.num_rows(); ++row) {
    const ParticleId a = s.id[list.owner[row]];
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
      const ParticleId b = s.id[list.partner[k]];
      o[a < b ? Pair{a, b} : Pair{b, a}] = a;
    }
  }
  return o;
}

// --- NeighborList carry-over under an arbitrary permutation -------------------------------

TEST(HistoryResort, CarriedByPairIdentityUnderRandomPermutation) {
  for (const unsigned seed : {11u, 12u, 13u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ux(0.0, 20.0), uy(0.0, 15.0), diam(0.85, 1.15),
        unit(0.0, 1.0);
    std::normal_distribution<double> hist(0.0, 1e-4);
    const double skin = 0.2;
    ParticleStore s;
    for (ParticleId id = 0; id < 350; ++id)
      s.add({.id = id, .x = ux(rng), .y = uy(rng), .radius = 0.5 * diam(rng),
             .frozen = unit(rng) < 0.1});
    const CellGrid grid = CellGrid::make(0.0, 20.0, 0.0, 15.0, 1.15 + skin, 2, 3);
    CellSort cells;
    cells.build(grid, s.x, s.y);
    NeighborList old_list;
    old_list.build(grid, cells, s, skin, NeighborList{}, {});
    for (auto& v : old_list.hist_x) v = hist(rng);
    for (auto& v : old_list.hist_y) v = hist(rng);
    const auto before = histories_by_id(s, old_list);
    const auto owners_before = owners_by_id(s, old_list);

    // New storage order: a random permutation (new k holds old perm[k]), and a few grains
    // moved so that some pairs leave the list and new ones enter.
    std::vector<Index> perm(s.size());
    std::iota(perm.begin(), perm.end(), Index{0});
    std::shuffle(perm.begin(), perm.end(), rng);
    ParticleStore t = s;
    t.reorder(perm);
    for (std::size_t i = 0; i < t.size(); ++i)
      if (!t.frozen[i] && unit(rng) < 0.1) {
        t.x[i] += 0.3 * (unit(rng) - 0.5);
        t.y[i] += 0.3 * (unit(rng) - 0.5);
      }
    CellSort cells2;
    cells2.build(grid, t.x, t.y);
    NeighborList list;
    list.build(grid, cells2, t, skin, old_list, perm);
    const auto after = histories_by_id(t, list);
    const auto owners_after = owners_by_id(t, list);

    int carried = 0, fresh = 0, flipped = 0;
    for (const auto& [pr, h] : after) {
      const auto it = before.find(pr);
      const Hist expected = it == before.end() ? Hist{0.0, 0.0} : it->second;
      EXPECT_TRUE(same_bits(h, expected))
          << "seed " << seed << " pair (" << pr.first << ", " << pr.second << "): " << h[0] << ", "
          << h[1] << " expected " << expected[0] << ", " << expected[1];
      if (it == before.end()) {
        ++fresh;
      } else {
        ++carried;
        flipped += owners_before.at(pr) != owners_after.at(pr) ? 1 : 0;
      }
    }
    // The case must exercise all three paths: carried in the same row, carried across a
    // change of owner (history negated), and new pairs starting at zero.
    EXPECT_GT(carried, 100) << "seed " << seed;
    EXPECT_GT(flipped, 10) << "seed " << seed;
    EXPECT_GT(fresh, 0) << "seed " << seed;
    std::printf("seed %u: %d pairs carried (%d with a new owner), %d new\n", seed, carried,
                flipped, fresh);
  }
}

// --- Sticking and sliding contacts in a running simulation -------------------------------

/// |trial tangential force| / Coulomb limit of a contact (contact-model.md steps 2-8, from the
/// stored history and the current velocities): < 1 sticks, = 1 slides.
double coulomb_ratio(const HookeParams& p, double dx, double dy, double radsum, double vrx,
                     double vry, double wsum, double meff, const Hist& s) {
  const double rsq = dx * dx + dy * dy, r = std::sqrt(rsq);
  const double vnnr = vrx * dx + vry * dy;
  const double ccel = p.kn * (radsum - r) / r - meff * p.gamma_n * vnnr / rsq;
  const double vtrx = vrx - dx * vnnr / rsq + dy * wsum / r;
  const double vtry = vry - dy * vnnr / rsq - dx * wsum / r;
  const double fsx = p.kt * s[0] + meff * p.gamma_t * vtrx;
  const double fsy = p.kt * s[1] + meff * p.gamma_t * vtry;
  return std::hypot(fsx, fsy) / (p.mu * std::abs(ccel * r));
}

double pair_ratio(const Simulation& sim, ParticleId a, ParticleId b) {
  const ParticleStore& s = sim.store();
  const auto idx = s.index_of_id();
  const Index i = idx[a], j = idx[b];
  const double mi = s.mass[i], mj = s.mass[j];
  const double meff = s.frozen[i] ? mj : (s.frozen[j] ? mi : mi * mj / (mi + mj));
  const Hist h = sim.list().history(i, j);
  return coulomb_ratio(sim.params().contact, s.x[i] - s.x[j], s.y[i] - s.y[j],
                       s.radius[i] + s.radius[j], s.vx[i] - s.vx[j], s.vy[i] - s.vy[j],
                       s.radius[i] * s.omega[i] + s.radius[j] * s.omega[j], meff, h);
}

double wall_ratio(const Simulation& sim, ParticleId a) {
  const ParticleStore& s = sim.store();
  const Index i = s.index_of_id()[a];
  const double W = sim.params().scene.width;
  const double dx = s.x[i] < W - s.x[i] ? s.x[i] : -(W - s.x[i]);
  return coulomb_ratio(sim.params().contact, dx, 0.0, s.radius[i], s.vx[i], s.vy[i],
                       s.radius[i] * s.omega[i], s.mass[i], {s.wall_sx[i], s.wall_sy[i]});
}

double floor_ratio(const Simulation& sim, ParticleId a) {
  const ParticleStore& s = sim.store();
  const Index i = s.index_of_id()[a];
  return coulomb_ratio(sim.params().contact, 0.0, s.y[i] - sim.params().scene.floor_surface(),
                       s.radius[i], s.vx[i], s.vy[i], s.radius[i] * s.omega[i], s.mass[i],
                       {s.floor_sx[i], s.floor_sy[i]});
}

/// Per-grain wall and floor histories by id.
std::map<ParticleId, std::array<double, 4>> flat_histories_by_id(const ParticleStore& s) {
  std::map<ParticleId, std::array<double, 4>> h;
  for (std::size_t i = 0; i < s.size(); ++i)
    h[s.id[i]] = {s.wall_sx[i], s.wall_sy[i], s.floor_sx[i], s.floor_sy[i]};
  return h;
}

// Overlap of every pressed contact: normal force kn delta = 20, a Coulomb limit
// mu kn delta = 6 against tangential loads of at most m g = 0.52 (sticking by 10x).
constexpr double kDelta = 1e-5;

enum Ids : ParticleId {
  kF1, kA, kB, kF2,          // sticking row: frozen, grain, smaller grain, frozen
  kF3, kC, kD, kF4,          // sliding row: grains spinning between frozen grains
  kW1, kF5,                  // grain pressed between the x = 0 wall and a frozen grain
  kW2, kF6,                  // spinning grain pressed against the x = W wall
  kRoll,                     // grain sliding on the analytic floor
  kE1, kE2                   // fliers crossing cells in the rows' block columns
};

/// Sticking and sliding contacts of every kind (grain-grain, grain-frozen, wall, floor),
/// far apart, plus two contact-free fliers whose cell changes permute the storage order.
SimParams scene_params() {
  SimParams p;
  p.contact.mu = 0.3;
  p.scene.width = 30.0;
  p.scene.walls = true;
  p.scene.gravity = true;
  p.scene.floor = true;
  p.scene.floor_model = FloorModel::kAnalytic;
  p.scene.orifices.clear();
  p.domain = {0.0, 30.0, 0.0, 60.0};
  p.neighbor.block_w = 4;
  p.neighbor.block_h = 0;
  p.recirculation.enabled = false;
  return p;
}

ParticleStore scene_store(const SimParams& p) {
  ParticleStore s;
  auto row = [&](ParticleId f0, ParticleId g0, ParticleId g1, ParticleId f1, double x0, double y,
                 double r1, double w) {
    double x = x0;
    s.add({.id = f0, .x = x, .y = y, .radius = 0.5, .frozen = true});
    x += 0.5 + 0.5 - kDelta;
    s.add({.id = g0, .x = x, .y = y, .omega = w, .radius = 0.5});
    x += 0.5 + r1 - kDelta;
    s.add({.id = g1, .x = x, .y = y, .omega = w, .radius = r1});
    x += r1 + 0.5 - kDelta;
    s.add({.id = f1, .x = x, .y = y, .radius = 0.5, .frozen = true});
  };
  // Added out of id order and out of cell order: the first build permutes everything.
  s.add({.id = kE1, .x = 9.2, .y = 17.0, .vy = 60.0, .radius = 0.45});
  row(kF3, kC, kD, kF4, 14.9, 30.3, 0.5, 40.0);
  row(kF1, kA, kB, kF2, 5.0, 20.3, 0.45, 0.0);
  s.add({.id = kE2, .x = 18.85, .y = 27.0, .vy = 60.0, .radius = 0.3});
  const double W = p.scene.width;
  s.add({.id = kW1, .x = 0.5 - kDelta, .y = 40.3, .radius = 0.5});
  s.add({.id = kF5, .x = 1.5 - 2 * kDelta, .y = 40.3, .radius = 0.5, .frozen = true});
  s.add({.id = kW2, .x = W - 0.5 + kDelta, .y = 40.3, .omega = 40.0, .radius = 0.5});
  s.add({.id = kF6, .x = W - 1.5 + 2 * kDelta, .y = 40.3, .radius = 0.5, .frozen = true});
  const double m = sphere_mass(0.5, 1.0);
  s.add({.id = kRoll, .x = 12.0, .y = p.scene.floor_surface() + 0.5 - m * p.scene.g / p.contact.kn,
         .vx = 0.5, .radius = 0.5});
  return s;
}

TEST(HistoryResort, StickingAndSlidingHistorySurviveRebuildBitwise) {
  const SimParams p = scene_params();
  Simulation sim(p, scene_store(p));
  sim.setup();
  // Precondition: each flier shares a block column with its row, so its cell changes move
  // the row's grains in storage order.
  {
    const auto& g = sim.grid();
    const auto& s = sim.store();
    const auto idx = s.index_of_id();
    auto column = [&](ParticleId id) { return g.clamp_cx(s.x[idx[id]]) / g.block_w; };
    ASSERT_EQ(column(kE1), column(kA));
    ASSERT_EQ(column(kE2), column(kC));
  }
  const std::vector<Pair> sticking = {{kF1, kA}, {kA, kB}, {kB, kF2}, {kW1, kF5}};
  const std::vector<Pair> sliding = {{kF3, kC}, {kC, kD}, {kD, kF4}, {kW2, kF6}};
  constexpr int kSteps = 3000;  // 0.075 tau: the spinning grains (w0 = 40) still spin
  int permuted = 0;
  double worst_stick = 0, worst_slide = 0;
  for (int n = 0; n < kSteps; ++n) {
    sim.step();
    const auto pairs_before = histories_by_id(sim.store(), sim.list());
    const auto flat_before = flat_histories_by_id(sim.store());
    const auto index_before = sim.store().index_of_id();
    sim.rebuild();
    const auto pairs_after = histories_by_id(sim.store(), sim.list());
    const auto flat_after = flat_histories_by_id(sim.store());
    permuted += index_before != sim.store().index_of_id() ? 1 : 0;
    // Same bits for every pair; a pair entering or leaving the list (it crossed the listing
    // cutoff during the step, so it is apart) must have, and get, a zero history.
    auto value = [](const std::map<Pair, Hist>& m, const Pair& pr) {
      const auto it = m.find(pr);
      return it == m.end() ? Hist{0.0, 0.0} : it->second;
    };
    std::map<Pair, Hist> all = pairs_before;
    all.insert(pairs_after.begin(), pairs_after.end());
    for (const auto& [pr, unused] : all)
      ASSERT_TRUE(same_bits(value(pairs_before, pr), value(pairs_after, pr)))
          << "pair (" << pr.first << ", " << pr.second << ") at step " << sim.step_count();
    for (const auto& [id, h] : flat_before)
      for (int c = 0; c < 4; ++c)
        ASSERT_TRUE(same_bits(h[c], flat_after.at(id)[c]))
            << "wall/floor history of id " << id << " at step " << sim.step_count();
    // The contacts are what they claim to be, after the initial transient (~2/gamma_n).
    if (n >= 1000 && n % 250 == 0) {
      for (const auto& [a, b] : sticking) {
        const auto& h = pairs_after.at(a < b ? Pair{a, b} : Pair{b, a});
        EXPECT_TRUE(h[0] != 0.0 || h[1] != 0.0) << a << "-" << b << " has no history";
        worst_stick = std::max(worst_stick, pair_ratio(sim, a, b));
      }
      for (const auto& [a, b] : sliding) {
        const auto& h = pairs_after.at(a < b ? Pair{a, b} : Pair{b, a});
        EXPECT_TRUE(h[0] != 0.0 || h[1] != 0.0) << a << "-" << b << " has no history";
        worst_slide = std::max(worst_slide, std::abs(pair_ratio(sim, a, b) - 1.0));
      }
      worst_stick = std::max(worst_stick, wall_ratio(sim, kW1));
      worst_slide = std::max(worst_slide, std::abs(wall_ratio(sim, kW2) - 1.0));
      worst_slide = std::max(worst_slide, std::abs(floor_ratio(sim, kRoll) - 1.0));
    }
  }
  std::printf("%d of %d rebuilds permuted the storage; sticking |Ft|/(mu Fn) <= %.3g, "
              "sliding | |Ft|/(mu Fn) - 1 | <= %.3g\n",
              permuted, kSteps, worst_stick, worst_slide);
  EXPECT_GT(permuted, 0) << "no rebuild changed the storage order: the test is vacuous";
  // Sticking: the design load/limit is m g / (2 mu kn delta) ~ 0.05; 0.5 leaves room for the
  // settled load distribution while staying clearly below the Coulomb limit.
  EXPECT_LT(worst_stick, 0.5);
  // Sliding: the stored history sits exactly on the limit for the half-step velocity; we
  // evaluate with the end-of-step velocity. The second half-kick changes the slip speed by
  // ~4e-5 relative, and the trial force is dominated by the damping (gtm vtr / fn ~ 45), so
  // the ratio moves by ~45 * 4e-5 = 2e-3 (measured 1.6e-3); 1e-2 bounds that and is still
  // far from a sticking contact (< 0.5).
  EXPECT_LT(worst_slide, 1e-2);
}

// --- Re-sort policy does not change the reference trajectory ------------------------------

// Same bounds as the LAMMPS agreement test: the two runs differ only in summation order, so
// round-off (~1e-12 d, ~1e-9 d/tau after 2000 chaotic steps) separates them; a history lost
// or misattributed in a re-sort shows up as 1e-6 or more.
constexpr double kPosTol = 1e-10;
constexpr double kVelTol = 1e-7;

TEST(HistoryResort, ResortEveryStepAndNeverAgreeOnReferenceRun) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  SimParams pe = test::reference_params(d), pn = test::reference_params(d);
  pe.neighbor.resort = ResortPolicy::kEveryStep;
  pn.neighbor.resort = ResortPolicy::kNever;
  Simulation every(pe, test::store_from(d)), never(pn, test::store_from(d));
  every.setup();
  never.setup();
  double pos = 0, vel = 0, spin = 0;
  for (int n = 1; n <= 2000; ++n) {
    every.step();
    never.step();
    if (n % 100 != 0) continue;
    const auto& a = every.store();
    const auto& b = never.store();
    const auto ib = b.index_of_id();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Index j = ib[a.id[i]];
      pos = std::max({pos, std::abs(a.x[i] - b.x[j]), std::abs(a.y[i] - b.y[j])});
      vel = std::max({vel, std::abs(a.vx[i] - b.vx[j]), std::abs(a.vy[i] - b.vy[j])});
      spin = std::max(spin, std::abs(a.omega[i] - b.omega[j]));
    }
    ASSERT_LT(pos, kPosTol) << "step " << n;
    ASSERT_LT(vel, kVelTol) << "step " << n;
    ASSERT_LT(spin, kVelTol) << "step " << n;
  }
  EXPECT_GT(never.rebuilds(), 1) << "the kNever run never rebuilt its list";
  std::printf("kEveryStep vs kNever over 2000 steps: |dx| %.3e  |dv| %.3e  |dw| %.3e "
              "(%lld vs %lld list builds)\n",
              pos, vel, spin, static_cast<long long>(every.rebuilds()),
              static_cast<long long>(never.rebuilds()));
}

}  // namespace
}  // namespace silodem
