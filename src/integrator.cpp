#include "integrator.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <type_traits>

#include "team_loop.hpp"
#include "wall_forces.hpp"

namespace silodem {

namespace {

/// What kick_drift_range reports.
enum class Watch {
  kAll,        // the whole DriftReport
  kPositions,  // as kAll, but new_exits counts every mobile grain below the exit line,
               // exited or not (an upper bound; no byte array in the loop, which would
               // make g++ vectorise 64 particles at a time and leave long scalar tails)
  kNothing,    // no report (the fused step knows it already)
};

/// Kick-drift of particles [lo, hi); returns that range's report. With Apply = false it
/// only computes the report the same kick-drift would give, storing nothing (the same
/// arithmetic, so the same bits).
/// Store is const exactly when Apply is false.
template <bool PendingKick, bool Apply, Watch What = Watch::kAll, class Store>
DriftReport kick_drift_range(Store& s, double dt, double g, const WatchLines& lines, long lo,
                             long hi) {
  static_assert(Apply == !std::is_const_v<Store>);
  const double dth = 0.5 * dt;
  auto* __restrict x = s.x.data();
  auto* __restrict y = s.y.data();
  auto* __restrict vx = s.vx.data();
  auto* __restrict vy = s.vy.data();
  auto* __restrict w = s.omega.data();
  auto* __restrict fx = s.fx.data();
  auto* __restrict fy = s.fy.data();
  auto* __restrict tq = s.torque.data();
  const double* __restrict m = s.mass.data();
  const double* __restrict im = s.inv_mass.data();
  const double* __restrict ii = s.inv_inertia.data();
  const double* __restrict xb = s.x_build.data();
  const double* __restrict yb = s.y_build.data();
  const std::uint8_t* __restrict exited = s.exited.data();
  const double exit_y = lines.exit_y, removal_y = lines.removal_y;
  double dmax = 0.0, mmax = 0.0;
  long new_exits = 0, below_removal = 0, nonfinite = 0;
#pragma omp simd reduction(max : dmax, mmax) reduction(+ : new_exits, below_removal, nonfinite)
  for (long i = lo; i < hi; ++i) {
    const double dtfm = dth * im[i];
    const double dtir = dth * ii[i];
    double vxi = vx[i], vyi = vy[i], wi = w[i];
    if constexpr (PendingKick) {
      vxi += dtfm * fx[i];
      vyi += dtfm * fy[i];
      wi += dtir * tq[i];
    }
    vxi += dtfm * fx[i];
    vyi += dtfm * fy[i];
    const double xi = x[i] + dt * vxi;
    const double yi = y[i] + dt * vyi;
    // The move as applied (read before the store below).
    const double mvx = xi - x[i], mvy = yi - y[i];
    wi += dtir * tq[i];
    if constexpr (Apply) {
      vx[i] = vxi;
      vy[i] = vyi;
      x[i] = xi;
      y[i] = yi;
      w[i] = wi;
      fx[i] = 0.0;
      // Gravity first, as LAMMPS adds it (after the pairs there; the sum differs by round-off).
      fy[i] = im[i] != 0.0 ? -(m[i] * g) : 0.0;
      tq[i] = 0.0;
    }
    if constexpr (What != Watch::kNothing) {
      const double ddx = xi - xb[i], ddy = yi - yb[i];
      const double d2 = ddx * ddx + ddy * ddy;
      dmax = d2 > dmax ? d2 : dmax;
      const double m2 = mvx * mvx + mvy * mvy;
      mmax = m2 > mmax ? m2 : mmax;
      // A NaN is no larger than anything: counted apart so that it forces a rebuild (which
      // names the particle).
      nonfinite += d2 <= std::numeric_limits<double>::max() ? 0 : 1;
      const bool mobile = im[i] != 0.0;
      if constexpr (What == Watch::kAll)
        new_exits += mobile && exited[i] == 0 && yi < exit_y ? 1 : 0;
      else
        new_exits += mobile && yi < exit_y ? 1 : 0;
      below_removal += mobile && yi < removal_y ? 1 : 0;
    }
  }
  return {dmax, new_exits, below_removal, nonfinite, mmax};
}

DriftReport kick_drift_share(ParticleStore& s, double dt, double g, const WatchLines& lines,
                             bool pending_kick, std::pair<long, long> share) {
  const auto [lo, hi] = share;
  return pending_kick ? kick_drift_range<true, true>(s, dt, g, lines, lo, hi)
                      : kick_drift_range<false, true>(s, dt, g, lines, lo, hi);
}

}  // namespace

void kick_drift_particles(ParticleStore& s, double dt, double g, const WatchLines& lines,
                          bool pending_kick, long lo, long hi) {
  if (pending_kick)
    kick_drift_range<true, true, Watch::kNothing>(s, dt, g, lines, lo, hi);
  else
    kick_drift_range<false, true, Watch::kNothing>(s, dt, g, lines, lo, hi);
}

DriftReport predict_kick_drift(const ParticleStore& s, double dt, double g, const WatchLines& lines,
                               long lo, long hi) {
  DriftReport r = kick_drift_range<true, false, Watch::kPositions>(s, dt, g, lines, lo, hi);
  // Grains below the exit line are few and in the blocks over the orifices: only there are
  // the exit marks read.
  if (r.new_exits > 0)
    r.new_exits = kick_drift_range<true, false>(s, dt, g, lines, lo, hi).new_exits;
  return r;
}

DriftReport kick_drift_ahead(ParticleStore& s, double dt, double g, const WatchLines& lines,
                             long lo, long hi) {
  DriftReport r = kick_drift_range<true, true, Watch::kPositions>(s, dt, g, lines, lo, hi);
  // As predict_kick_drift: the exit marks are read only where a grain is below the line.
  if (r.new_exits > 0) {
    long n = 0;
    for (long i = lo; i < hi; ++i)
      n += s.inv_mass[i] != 0.0 && s.exited[i] == 0 && s.y[i] < lines.exit_y ? 1 : 0;
    r.new_exits = n;
  }
  return r;
}

DriftReport merge_reports(const DriftReport& a, const DriftReport& b) {
  return {std::max(a.max_disp_sq, b.max_disp_sq), a.new_exits + b.new_exits,
          a.below_removal + b.below_removal, a.nonfinite + b.nonfinite,
          std::max(a.max_move_sq, b.max_move_sq)};
}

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
// Two sets, alternating with the barrier's generation, so that two reductions need no
// barrier between them: a thread can only reach the next-but-one after all have read this one.
PartialReport g_partial[2][kMaxTeam];

}  // namespace

DriftReport reduce_report_team(const DriftReport& mine) {
  const int nt = omp_get_num_threads();
  if (nt == 1) return mine;
  if (nt > kMaxTeam) {
    // A team larger than the slots: combine under a lock (rare, slower).
    return team_reduce_by_barrier(mine, merge_reports);
  }
  // Every thread enters between the same two barriers: it sees the same generation.
  PartialReport* slots = g_partial[TeamBarrier::shared().generation() & 1u];
  slots[omp_get_thread_num()].report = mine;
  team_barrier();
  // Max and integer sum: every thread gets the same value, whatever the order.
  DriftReport all;
  for (int t = 0; t < nt; ++t) all = merge_reports(all, slots[t].report);
  return all;
}

DriftReport kick_drift_team(ParticleStore& s, double dt, double g, const WatchLines& lines,
                            bool pending_kick, std::pair<long, long> share) {
  return reduce_report_team(kick_drift_share(s, dt, g, lines, pending_kick, share));
}

void second_kick(ParticleStore& s, double dt) {
  // Not a structured binding: clang 14 cannot use one inside the simd loop.
  const std::pair<long, long> share = thread_share(static_cast<long>(s.size()));
  const long lo = share.first, hi = share.second;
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

template <bool UpdateHistory, bool Friction, class Loop>
void flat_walls(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                std::span<const Index> walls, std::span<const Index> floor, Loop&& loop) {
  loop(static_cast<long>(walls.size()), [&](long q) {
    const Index i = walls[q];
    side_wall_force<UpdateHistory, Friction>(p, scene.width, s.x[i], s.radius[i], s.vx[i], s.vy[i],
                                             s.omega[i], s.mass[i], s.fx[i], s.fy[i], s.torque[i],
                                             s.wall_sx[i], s.wall_sy[i]);
  });
  loop(static_cast<long>(floor.size()), [&](long q) {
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
    flat_walls<decltype(update)::value, decltype(friction)::value>(
        s, scene, p, wall_candidates, floor_candidates,
        [](long n, auto&& body) { team_for_static(n, body); });
  });
}

void flat_wall_forces_serial(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                             std::span<const Index> wall_candidates,
                             std::span<const Index> floor_candidates, bool update_history) {
  with_law_variant(update_history, p, [&](auto update, auto friction) {
    flat_walls<decltype(update)::value, decltype(friction)::value>(
        s, scene, p, wall_candidates, floor_candidates, [](long n, auto&& body) {
          for (long q = 0; q < n; ++q) body(q);
        });
  });
}

}  // namespace silodem
