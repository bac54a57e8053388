#include "integrator.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>

#include "team_loop.hpp"
#include "wall_forces.hpp"

namespace silodem {

namespace {

/// Kick-drift of particles [lo, hi); returns that range's report.
template <bool PendingKick>
DriftReport kick_drift_range(ParticleStore& s, double dt, double g, const WatchLines& lines,
                             long lo, long hi) {
  const double dth = 0.5 * dt;
  double* __restrict x = s.x.data();
  double* __restrict y = s.y.data();
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict w = s.omega.data();
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  const double* __restrict m = s.mass.data();
  const double* __restrict im = s.inv_mass.data();
  const double* __restrict ii = s.inv_inertia.data();
  const double* __restrict xb = s.x_build.data();
  const double* __restrict yb = s.y_build.data();
  const std::uint8_t* __restrict exited = s.exited.data();
  const double exit_y = lines.exit_y, removal_y = lines.removal_y;
  double dmax = 0.0;
  long new_exits = 0, below_removal = 0, nonfinite = 0;
#pragma omp simd reduction(max : dmax) reduction(+ : new_exits, below_removal, nonfinite)
  for (long i = lo; i < hi; ++i) {
    const double dtfm = dth * im[i];
    const double dtir = dth * ii[i];
    if constexpr (PendingKick) {
      vx[i] += dtfm * fx[i];
      vy[i] += dtfm * fy[i];
      w[i] += dtir * tq[i];
    }
    vx[i] += dtfm * fx[i];
    vy[i] += dtfm * fy[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    w[i] += dtir * tq[i];
    fx[i] = 0.0;
    // Gravity first, as LAMMPS adds it (after the pairs there; the sum differs by round-off).
    fy[i] = im[i] != 0.0 ? -(m[i] * g) : 0.0;
    tq[i] = 0.0;
    const double ddx = x[i] - xb[i], ddy = y[i] - yb[i];
    const double d2 = ddx * ddx + ddy * ddy;
    dmax = d2 > dmax ? d2 : dmax;
    // A NaN is no larger than anything: counted apart so that it forces a rebuild (which
    // names the particle).
    nonfinite += d2 <= std::numeric_limits<double>::max() ? 0 : 1;
    const bool mobile = im[i] != 0.0;
    new_exits += mobile && exited[i] == 0 && y[i] < exit_y ? 1 : 0;
    below_removal += mobile && y[i] < removal_y ? 1 : 0;
  }
  return {dmax, new_exits, below_removal, nonfinite};
}

DriftReport kick_drift_share(ParticleStore& s, double dt, double g, const WatchLines& lines,
                             bool pending_kick, std::pair<long, long> share) {
  const auto [lo, hi] = share;
  return pending_kick ? kick_drift_range<true>(s, dt, g, lines, lo, hi)
                      : kick_drift_range<false>(s, dt, g, lines, lo, hi);
}

}  // namespace

DriftReport kick_drift(ParticleStore& s, double dt, double g, const WatchLines& lines,
                       bool pending_kick) {
  DriftReport r;
#pragma omp parallel
  {
    const DriftReport mine =
        kick_drift_team(s, dt, g, lines, pending_kick, thread_share(static_cast<long>(s.size())));
    if (omp_get_thread_num() == 0) r = mine;
  }
  return r;
}

namespace {

/// One thread's partial report, on its own cache line.
struct alignas(64) PartialReport {
  DriftReport report;
};

constexpr int kMaxTeam = 1024;
PartialReport g_partial[kMaxTeam];

}  // namespace

DriftReport kick_drift_team(ParticleStore& s, double dt, double g, const WatchLines& lines,
                            bool pending_kick, std::pair<long, long> share) {
  const int nt = omp_get_num_threads();
  if (nt == 1) return kick_drift_share(s, dt, g, lines, pending_kick, share);
  if (nt > kMaxTeam) {
    // A team larger than the slots: combine under a lock (rare, slower).
    DriftReport mine = kick_drift_share(s, dt, g, lines, pending_kick, share);
    static DriftReport shared;
    team_single([] { shared = DriftReport{}; });
#pragma omp critical(silodem_drift_report)
    {
      shared.max_disp_sq = std::max(shared.max_disp_sq, mine.max_disp_sq);
      shared.new_exits += mine.new_exits;
      shared.below_removal += mine.below_removal;
      shared.nonfinite += mine.nonfinite;
    }
    team_barrier();
    mine = shared;
    team_barrier();
    return mine;
  }
  g_partial[omp_get_thread_num()].report = kick_drift_share(s, dt, g, lines, pending_kick, share);
  team_barrier();
  // Max and integer sum: every thread gets the same value, whatever the order.
  DriftReport all;
  for (int t = 0; t < nt; ++t) {
    all.max_disp_sq = std::max(all.max_disp_sq, g_partial[t].report.max_disp_sq);
    all.new_exits += g_partial[t].report.new_exits;
    all.below_removal += g_partial[t].report.below_removal;
    all.nonfinite += g_partial[t].report.nonfinite;
  }
  return all;
}

void second_kick(ParticleStore& s, double dt) {
  const auto [lo, hi] = thread_share(static_cast<long>(s.size()));
  const double dth = 0.5 * dt;
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict w = s.omega.data();
  const double* __restrict fx = s.fx.data();
  const double* __restrict fy = s.fy.data();
  const double* __restrict tq = s.torque.data();
  const double* __restrict im = s.inv_mass.data();
  const double* __restrict ii = s.inv_inertia.data();
#pragma omp simd
  for (long i = lo; i < hi; ++i) {
    const double dtfm = dth * im[i];
    vx[i] += dtfm * fx[i];
    vy[i] += dtfm * fy[i];
    w[i] += dth * ii[i] * tq[i];
  }
  team_barrier();
}

namespace {

template <bool UpdateHistory, bool Friction>
void flat_walls(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                std::span<const Index> walls, std::span<const Index> floor) {
  team_for_static(static_cast<long>(walls.size()), [&](long q) {
    const Index i = walls[q];
    side_wall_force<UpdateHistory, Friction>(p, scene.width, s.x[i], s.radius[i], s.vx[i], s.vy[i],
                                             s.omega[i], s.mass[i], s.fx[i], s.fy[i], s.torque[i],
                                             s.wall_sx[i], s.wall_sy[i]);
  });
  team_for_static(static_cast<long>(floor.size()), [&](long q) {
    const Index i = floor[q];
    analytic_floor_force<UpdateHistory, Friction>(p, scene, s.x[i], s.y[i], s.radius[i], s.vx[i],
                                                  s.vy[i], s.omega[i], s.mass[i], s.fx[i], s.fy[i],
                                                  s.torque[i], s.floor_sx[i], s.floor_sy[i]);
  });
}

}  // namespace

void flat_wall_forces(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                      std::span<const Index> wall_candidates,
                      std::span<const Index> floor_candidates, bool update_history) {
  with_law_variant(update_history, p, [&](auto update, auto friction) {
    flat_walls<decltype(update)::value, decltype(friction)::value>(s, scene, p, wall_candidates,
                                                                   floor_candidates);
  });
}

}  // namespace silodem
