#pragma once
#include "hooke_history.hpp"
#include "scene_geometry.hpp"

namespace silodem {

/// Contact of grain (x, y, R) with a flat partner of infinite mass: the side walls, the
/// analytic floor or an orifice edge. (dx, dy) points from the contact point to the centre.
template <bool UpdateHistory, bool Friction>
inline void flat_contact(const HookeParams& p, double dx, double dy, double R, double vx, double vy,
                         double w, double m, double& fx, double& fy, double& t, double& sx,
                         double& sy) {
  const double rsq = dx * dx + dy * dy;
  if (rsq > R * R) {
    sx = 0.0;
    sy = 0.0;
    return;
  }
  const ContactResult c =
      hooke_history_contact<UpdateHistory, Friction>(p, dx, dy, rsq, R, vx, vy, R * w, m, sx, sy);
  fx += c.fx;
  fy += c.fy;
  t -= R * c.tor;
}

/// Side walls x = 0 and x = W: only the nearer plane counts, one history per grain.
template <bool UpdateHistory, bool Friction>
inline void side_wall_force(const HookeParams& p, double W, double x, double R, double vx,
                            double vy, double w, double m, double& fx, double& fy, double& t,
                            double& sx, double& sy) {
  const double lo = x, hi = W - x;
  const double dx = lo < hi ? lo : -hi;
  flat_contact<UpdateHistory, Friction>(p, dx, 0.0, R, vx, vy, w, m, fx, fy, t, sx, sy);
}

/// The analytic floor's partner of a grain at (x, y) with radius R: false if it is farther
/// than R from the floor line, else (dx, dy) from the nearest floor point (the plane
/// y = floor_surface outside the orifices, the nearer orifice edge inside one).
inline bool analytic_floor_offset(const SceneGeometry& s, double x, double y, double R,
                                  double& dx, double& dy) {
  dy = y - s.floor_surface();
  // Far from the floor: no contact (R <= 1 and grains never sit deeper than R below it).
  if (dy > R || dy < -R) return false;
  const int k = s.orifice_at(x);
  if (k < 0) {
    dx = 0.0;
    return true;
  }
  const Orifice& o = s.orifices[k];
  dx = x - ((x - o.left() < o.right() - x) ? o.left() : o.right());
  return true;
}

/// Whether a grain touches the analytic floor (the contact test of flat_contact).
inline bool touches_analytic_floor(const SceneGeometry& s, double x, double y, double R) {
  double dx = 0.0, dy = 0.0;
  return analytic_floor_offset(s, x, y, R, dx, dy) && dx * dx + dy * dy <= R * R;
}

/// Analytic floor: the plane y = floor_surface outside the orifices, and the orifice edges
/// as corner points, one history per grain.
template <bool UpdateHistory, bool Friction>
inline void analytic_floor_force(const HookeParams& p, const SceneGeometry& s, double x, double y,
                                 double R, double vx, double vy, double w, double m, double& fx,
                                 double& fy, double& t, double& sx, double& sy) {
  double dx = 0.0, dy = 0.0;
  if (!analytic_floor_offset(s, x, y, R, dx, dy)) {
    sx = 0.0;
    sy = 0.0;
    return;
  }
  flat_contact<UpdateHistory, Friction>(p, dx, dy, R, vx, vy, w, m, fx, fy, t, sx, sy);
}

}  // namespace silodem
