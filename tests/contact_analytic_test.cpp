#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "test_support.hpp"

namespace silodem {
namespace {

// Head-on collisions: restitution and contact time against the damped-oscillator solution
// delta(t) = (v/omega_d) exp(-gamma_n t/2) sin(omega_d t), which returns to delta = 0 at
// t_c = pi/omega_d with speed e_n v. Discretisation error at dt = 2.5e-5 (t_c/dt = 42-64):
// velocity Verlet raises the frequency by (omega dt)^2/24 = 1e-4 to 2.3e-4, and the damping
// sees the half-kicked velocity v(t - dt/2) = v - (dt/2) a, i.e. an extra stiffness
// kn gamma_n dt/2, raising it by gamma_n dt/4 = 3.1e-4: t_c comes out short by 4-5.5e-4
// (measured: -4.1e-4 wall, -5.2e-4 pair; halving dt halves it). The damping force switching
// on and off mid-step misplaces its impulse by up to meff gamma_n v dt/2 at each end (sign set
// by the entry phase), so e_n is off by at most gamma_n dt / e_n = 1.3e-3 (measured up to
// 1.2e-3, varying with the phase). Both stay well below 0.5 %: no finer dt is needed.
// Entry and exit are interpolated (the gap is linear in time outside contact); a step count
// alone would be off by up to one step (dt/t_c = 1.6-2.4 %).
// 0.5 % also separates meff = m/2 from meff = m (e_n 0.9720 vs 0.9606 differ by 1.2 %).
constexpr double kAnalyticTol = 5e-3;  // the 0.5 %: 4x the worst-case error derived above

constexpr double kCentreY = 50.0;  // far from the (unused) floor line: no exit bookkeeping

/// An empty scene: no gravity, no floor, walls only when asked; recirculation off.
SimParams free_space(bool walls, double width = 90.0) {
  SimParams p;
  p.contact.mu = 0.3;
  p.scene.width = width;
  p.scene.walls = walls;
  p.scene.gravity = false;
  p.scene.floor = false;
  p.scene.orifices.clear();
  p.recirculation.enabled = false;
  p.domain = {0.0, width, 0.0, 100.0};
  return p;
}

struct Collision {
  double t_contact = 0;      // interpolated time with overlap
  long steps_in_contact = 0; // steps whose end state overlaps
  double restitution = 0;    // outgoing / incoming normal relative speed
};

/// Steps until the gap (>= 0 apart) has closed and reopened, interpolating both crossings
/// linearly; `approach` is the normal relative speed (positive while closing).
Collision run_collision(Simulation& sim, const std::function<double()>& gap,
                        const std::function<double()>& approach) {
  Collision c;
  sim.setup();
  const double dt = sim.params().contact.dt;
  const double v_in = approach();
  double g_prev = gap();
  double t_in = -1, t_out = -1;
  for (int n = 0; n < 1000000 && t_out < 0; ++n) {
    sim.step();
    const double g = gap();
    const double t = sim.time();
    if (t_in < 0 && g < 0) t_in = t - dt * (-g) / (g_prev - g);
    if (t_in >= 0 && g < 0) ++c.steps_in_contact;
    if (t_in >= 0 && g >= 0) t_out = t - dt * g / (g - g_prev);
    g_prev = g;
  }
  EXPECT_GE(t_out, 0) << "the collision never ended";
  // After separation no force acts: the velocity is final.
  for (int n = 0; n < 5; ++n) sim.step();
  c.t_contact = t_out - t_in;
  c.restitution = -approach() / v_in;
  return c;
}

constexpr double kSpeeds[] = {0.01, 0.1, 1.0, 5.0};

/// Gap that the pair closes in `steps` steps at relative speed v (fractional: mid-step entry).
double approach_gap(double v, double dt, double steps) { return v * dt * steps; }

void check_pair(double d1, double d2, bool second_frozen) {
  for (int k = 0; k < 4; ++k) {
    const double v = kSpeeds[k];
    SimParams p = free_space(false);
    const double r1 = 0.5 * d1, r2 = 0.5 * d2;
    // A different entry phase per speed: the mid-step switch-on error is sampled, not fixed.
    const double gap0 = approach_gap(v, p.contact.dt, 10.37 + 0.23 * k);
    ParticleStore s;
    // Grain 0 moves right, grain 1 left (or is frozen); the relative speed is v.
    const double v1 = second_frozen ? v : 0.5 * v, v2 = second_frozen ? 0.0 : -0.5 * v;
    s.add({.id = 0, .x = 40.0, .y = kCentreY, .vx = v1, .radius = r1});
    s.add({.id = 1, .x = 40.0 + r1 + r2 + gap0, .y = kCentreY, .vx = v2, .radius = r2,
           .frozen = second_frozen});
    const double m1 = sphere_mass(r1, 1.0), m2 = sphere_mass(r2, 1.0);
    const double meff = second_frozen ? m1 : m1 * m2 / (m1 + m2);
    Simulation sim(p, std::move(s));
    // store() after every step: it completes the step (the deferred second half-kick).
    auto at = [&](ParticleId id) { return sim.store().index_of_id()[id]; };
    const Collision c = run_collision(
        sim, [&] { return sim.store().x[at(1)] - sim.store().x[at(0)] - (r1 + r2); },
        [&] { return sim.store().vx[at(0)] - sim.store().vx[at(1)]; });
    const double tc = contact_time(p.contact, meff), en = restitution(p.contact, meff);
    std::printf("pair d %.2f/%.2f%s v %-5g: t_c %.6e (analytic %.6e, rel %.1e; steps*dt rel %.1e)"
                "  e %.6f (analytic %.6f, rel %.1e)\n",
                d1, d2, second_frozen ? " frozen" : "", v, c.t_contact, tc,
                c.t_contact / tc - 1, c.steps_in_contact * p.contact.dt / tc - 1, c.restitution,
                en, c.restitution / en - 1);
    EXPECT_NEAR(c.t_contact / tc, 1.0, kAnalyticTol) << "v = " << v;
    EXPECT_NEAR(c.restitution / en, 1.0, kAnalyticTol) << "v = " << v;
  }
}

TEST(ContactAnalytic, EqualGrainsHeadOn) { check_pair(1.0, 1.0, false); }

// meff = m1 m2 / (m1 + m2) for unequal grains; the extreme pair of the 15 % polydispersity.
TEST(ContactAnalytic, UnequalGrainsHeadOn) { check_pair(0.85, 1.15, false); }

// A frozen partner counts as infinitely heavy: meff = m of the moving grain.
TEST(ContactAnalytic, GrainOnFrozenGrainHeadOn) { check_pair(1.0, 1.0, true); }

TEST(ContactAnalytic, GrainWallHeadOn) {
  constexpr double kWidth = 20.0;
  for (const bool high_wall : {false, true}) {
    for (int k = 0; k < 4; ++k) {
      const double v = kSpeeds[k];
      const SimParams p = free_space(true, kWidth);
      const double R = 0.5;
      const double gap0 = approach_gap(v, p.contact.dt, 7.61 + 0.23 * k);
      ParticleStore s;
      if (high_wall)
        s.add({.id = 0, .x = kWidth - R - gap0, .y = kCentreY, .vx = v, .radius = R});
      else
        s.add({.id = 0, .x = R + gap0, .y = kCentreY, .vx = -v, .radius = R});
      Simulation sim(p, std::move(s));
      // Touching is contact for walls; the gap crossing zero is the same instant either way.
      const Collision c = run_collision(
          sim, [&] { return high_wall ? kWidth - sim.store().x[0] - R : sim.store().x[0] - R; },
          [&] { return high_wall ? sim.store().vx[0] : -sim.store().vx[0]; });
      const double meff = sphere_mass(R, 1.0);
      const double tc = contact_time(p.contact, meff), en = restitution(p.contact, meff);
      std::printf("wall %s v %-5g: t_c %.6e (analytic %.6e, rel %.1e; steps*dt rel %.1e)"
                  "  e %.6f (analytic %.6f, rel %.1e)\n",
                  high_wall ? "x=W" : "x=0", v, c.t_contact, tc, c.t_contact / tc - 1,
                  c.steps_in_contact * p.contact.dt / tc - 1, c.restitution, en,
                  c.restitution / en - 1);
      EXPECT_NEAR(c.t_contact / tc, 1.0, kAnalyticTol) << "v = " << v;
      EXPECT_NEAR(c.restitution / en, 1.0, kAnalyticTol) << "v = " << v;
    }
  }
}

// A grain launched without spin on a flat frictional floor slides with friction mu m g until
// its contact point stops slipping; angular momentum about the contact point is conserved, so
// it then rolls at v0 m R^2 / (m R^2 + I) = 5/7 v0 (I = 0.4 m R^2). In this model the floor
// contact point moves at vx + R omega (spin about z, floor below), so rolling is vx = -R omega.
TEST(ContactAnalytic, SlidingGrainEndsRollingAtFiveSevenths) {
  SimParams p;
  p.contact.mu = 0.3;
  p.scene.walls = false;
  p.scene.gravity = true;
  p.scene.floor = true;
  p.scene.floor_model = FloorModel::kAnalytic;
  p.scene.orifices.clear();
  p.recirculation.enabled = false;
  const double R = 0.5, m = sphere_mass(R, 1.0), g = p.scene.g, mu = p.contact.mu;
  const double v0 = 0.5;
  // Start at the static overlap m g / kn so that the normal force is m g from the first step.
  const double y0 = p.scene.floor_surface() + R - m * g / p.contact.kn;
  ParticleStore s;
  s.add({.id = 0, .x = 10.0, .y = y0, .vx = v0, .radius = R});
  Simulation sim(p, std::move(s));
  sim.setup();
  // Slip decays at mu g (1 + m R^2 / I) = 3.5 mu g.
  const double t_stick = v0 / (3.5 * mu * g);
  const auto n_stick = static_cast<long>(t_stick / p.contact.dt);
  double t_stopped = -1;
  double vx_half = 0;
  for (long n = 0; n < n_stick + n_stick / 2; ++n) {
    sim.step();
    const auto& st = sim.store();  // after the step: completes its deferred half-kick
    if (n + 1 == n_stick / 2) vx_half = st.vx[0];
    if (t_stopped < 0 && st.vx[0] + R * st.omega[0] <= 0.0) t_stopped = sim.time();
  }
  const auto& st = sim.store();
  const double ratio = st.vx[0] / v0;
  const double rolling = -R * st.omega[0] / st.vx[0];
  const double decel = (v0 - vx_half) / (0.5 * n_stick * p.contact.dt);
  std::printf("rolling: vx/v0 %.7f (5/7 = %.7f, rel %.1e), -R w/vx %.7f, slip stopped at %.5f "
              "(analytic %.5f), sliding deceleration %.6f (mu g = %.6f)\n",
              ratio, 5.0 / 7.0, ratio / (5.0 / 7.0) - 1, rolling, t_stopped, t_stick, decel,
              mu * g);
  // 1 % from the issue; the expected error is far smaller: the normal force is m g to the
  // static overlap's 1e-7 relative, the lever arm R vs R - delta differs by 5e-7, and the slip
  // stops within one step (dt/t_stick = 5e-5).
  EXPECT_NEAR(ratio, 5.0 / 7.0, 0.01 * 5.0 / 7.0);
  // Rolling without slip at the end: the tangential spring's residual oscillation is damped
  // within ~2/(3.5 gamma_t) = 0.02 tau, far less than the t_stick/2 = 0.24 tau we wait, so 1 %.
  EXPECT_NEAR(rolling, 1.0, 0.01);
  // Same 1 % for the kinematics of the sliding phase (friction exactly mu m g while sliding).
  EXPECT_NEAR(t_stopped / t_stick, 1.0, 0.01);
  EXPECT_NEAR(decel / (mu * g), 1.0, 0.01);
}

}  // namespace
}  // namespace silodem
