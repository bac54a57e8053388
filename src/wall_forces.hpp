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

/// Analytic floor: the plane y = floor_surface outside the orifices, and the orifice edges
/// as corner points, one history per grain.
template <bool UpdateHistory, bool Friction>
inline void analytic_floor_force(const HookeParams& p, const SceneGeometry& s, double x, double y,
                                 double R, double vx, double vy, double w, double m, double& fx,
                                 double& fy, double& t, double& sx, double& sy) {
  const double ys = s.floor_surface();
  const double dy = y - ys;
  // Far from the floor: no contact (R <= 1 and grains never sit deeper than R below it).
  if (dy > R || dy < -R) {
    sx = 0.0;
    sy = 0.0;
    return;
  }
  const int k = s.orifice_at(x);
  if (k < 0) {
    flat_contact<UpdateHistory, Friction>(p, 0.0, dy, R, vx, vy, w, m, fx, fy, t, sx, sy);
    return;
  }
  const Orifice& o = s.orifices[k];
  const double ex = (x - o.left() < o.right() - x) ? o.left() : o.right();
  flat_contact<UpdateHistory, Friction>(p, x - ex, dy, R, vx, vy, w, m, fx, fy, t, sx, sy);
}

}  // namespace silodem
