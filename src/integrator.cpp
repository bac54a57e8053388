#include "integrator.hpp"

#include "wall_forces.hpp"

namespace silodem {

DriftReport kick_drift(ParticleStore& s, double dt, double floor_y) {
  const long n = static_cast<long>(s.size());
  const double dth = 0.5 * dt;
  double* __restrict x = s.x.data();
  double* __restrict y = s.y.data();
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict w = s.omega.data();
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  const double* __restrict im = s.inv_mass.data();
  const double* __restrict ii = s.inv_inertia.data();
  const double* __restrict xb = s.x_build.data();
  const double* __restrict yb = s.y_build.data();
  double dmax = 0.0;
  long below = 0;
#pragma omp parallel for simd schedule(static) reduction(max : dmax) reduction(+ : below)
  for (long i = 0; i < n; ++i) {
    const double dtfm = dth * im[i];
    vx[i] += dtfm * fx[i];
    vy[i] += dtfm * fy[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    w[i] += dth * ii[i] * tq[i];
    fx[i] = 0.0;
    fy[i] = 0.0;
    tq[i] = 0.0;
    const double ddx = x[i] - xb[i], ddy = y[i] - yb[i];
    const double d2 = ddx * ddx + ddy * ddy;
    dmax = d2 > dmax ? d2 : dmax;
    below += (y[i] < floor_y && im[i] != 0.0) ? 1 : 0;
  }
  return {dmax, below};
}

namespace {

template <bool UpdateHistory>
void external_loop(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p, bool kick) {
  const long n = static_cast<long>(s.size());
  const double dth = 0.5 * p.dt;
  const double g = scene.gravity ? scene.g : 0.0;
  const bool walls = scene.walls;
  const bool analytic_floor = scene.floor && scene.floor_model == FloorModel::kAnalytic;
  const double W = scene.width;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (s.frozen[i]) {
      // Frozen particles: force and torque zeroed (LAMMPS fix freeze).
      s.fx[i] = s.fy[i] = s.torque[i] = 0.0;
      continue;
    }
    double fx = s.fx[i], fy = s.fy[i], t = s.torque[i];
    const double m = s.mass[i];
    // Gravity.
    fy -= m * g;
    // Walls.
    if (walls)
      side_wall_force<UpdateHistory>(p, W, s.x[i], s.radius[i], s.vx[i], s.vy[i], s.omega[i], m,
                                     fx, fy, t, s.wall_sx[i], s.wall_sy[i]);
    if (analytic_floor)
      analytic_floor_force<UpdateHistory>(p, scene, s.x[i], s.y[i], s.radius[i], s.vx[i], s.vy[i],
                                          s.omega[i], m, fx, fy, t, s.floor_sx[i], s.floor_sy[i]);
    s.fx[i] = fx;
    s.fy[i] = fy;
    s.torque[i] = t;
    if (kick) {
      const double dtfm = dth * s.inv_mass[i];
      s.vx[i] += dtfm * fx;
      s.vy[i] += dtfm * fy;
      s.omega[i] += dth * s.inv_inertia[i] * t;
    }
  }
}

}  // namespace

void external_forces_and_kick(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                              bool update_history, bool kick) {
  if (update_history)
    external_loop<true>(s, scene, p, kick);
  else
    external_loop<false>(s, scene, p, kick);
}

}  // namespace silodem
