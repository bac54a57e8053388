#pragma once
#include <cmath>
#include <type_traits>

namespace silodem {

/// Parameters of LAMMPS's gran/hooke/history law (reduced units; gamma in 1/time).
struct HookeParams {
  double kn = 2.0e6;
  double kt = 2.0 / 7.0 * 2.0e6;
  double gamma_n = 50.0;
  double gamma_t = 25.0;
  double mu = 0.1;
  double dt = 2.5e-5;
};

/// Force, torque lever and updated history of one contact, in the frame of partner i.
struct ContactResult {
  double fx, fy;  // force on i (j receives the opposite)
  double tor;     // n x F_t / r * r = (dx fsy - dy fsx) / r; torques are t -= R * tor
};

/// Hookean spring-dashpot with Coulomb-limited tangential history (contact-model.md steps 2-9).
///
/// dx, dy: centre of i minus centre (or contact point) of j; rsq = dx^2 + dy^2 (> 0);
/// radsum: R_i + R_j for grains, R_i for a wall; vrx, vry: v_i - v_j; wsum: R_i w_i + R_j w_j;
/// meff: effective mass; sx, sy: history, updated in place. UpdateHistory is false only for the
/// first (setup) evaluation of a run. Friction is false when mu = 0: the Coulomb limit is then
/// zero, so the tangential force and torque are zero whatever the history, and neither is
/// computed (the history is left as it is; the full law gives the same force bits).
template <bool UpdateHistory, bool Friction = true>
inline ContactResult hooke_history_contact(const HookeParams& p, double dx, double dy, double rsq,
                                           double radsum, double vrx, double vry, double wsum,
                                           double meff, double& sx, double& sy) {
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;
  // Normal.
  const double vnnr = vrx * dx + vry * dy;
  const double vnx = dx * vnnr * rsqinv;
  const double vny = dy * vnnr * rsqinv;
  const double damp = meff * p.gamma_n * vnnr * rsqinv;
  const double ccel = p.kn * (radsum - r) * rinv - damp;
  if constexpr (!Friction) return {dx * ccel, dy * ccel, 0.0};
  // Relative tangential velocity at the contact, with the rolling term.
  const double wr = wsum * rinv;
  const double vtrx = (vrx - vnx) + dy * wr;
  const double vtry = (vry - vny) - dx * wr;
  // History.
  double hx = sx, hy = sy;
  if constexpr (UpdateHistory) {
    hx += vtrx * p.dt;
    hy += vtry * p.dt;
  }
  const double shrmag2 = hx * hx + hy * hy;
  if constexpr (UpdateHistory) {
    const double rsht = (hx * dx + hy * dy) * rsqinv;
    hx -= rsht * dx;
    hy -= rsht * dy;
  }
  // Trial tangential force.
  const double gtm = meff * p.gamma_t;
  const double fsx = -(p.kt * hx + gtm * vtrx);
  const double fsy = -(p.kt * hy + gtm * vtry);
  // Coulomb limit (damping included in the normal force), branch-free: about a third of
  // the contacts of a packing slide, too many for a predictable branch.
  const double fn = p.mu * std::fabs(ccel * r);
  const double fs2 = fsx * fsx + fsy * fsy;
  const bool slide = fs2 > fn * fn;
  const bool rescale = slide && shrmag2 != 0.0;
  const double ratio = fn / std::sqrt(fs2);
  const double fscale = slide ? (rescale ? ratio : 0.0) : 1.0;
  // 1/kt once instead of two divisions per contact (LAMMPS divides; round-off only).
  const double inv_kt = 1.0 / p.kt;
  const double ax = gtm * vtrx * inv_kt;
  const double ay = gtm * vtry * inv_kt;
  sx = rescale ? ratio * (hx + ax) - ax : hx;
  sy = rescale ? ratio * (hy + ay) - ay : hy;
  const double ftx = fsx * fscale, fty = fsy * fscale;
  return {dx * ccel + ftx, dy * ccel + fty, rinv * (dx * fty - dy * ftx)};
}

/// Whether the tangential law can be skipped: with mu = 0 it adds exactly nothing.
inline bool frictionless(const HookeParams& p) {
  return p.mu == 0.0;
}

/// Calls f(std::bool_constant<UpdateHistory>, std::bool_constant<Friction>) for the law
/// variant that run-time flags select (the setup pass; mu = 0).
template <class F>
void with_law_variant(bool update_history, const HookeParams& p, F&& f) {
  const bool friction = !frictionless(p);
  if (update_history && friction)
    f(std::true_type{}, std::true_type{});
  else if (update_history)
    f(std::true_type{}, std::false_type{});
  else if (friction)
    f(std::false_type{}, std::true_type{});
  else
    f(std::false_type{}, std::false_type{});
}

/// Contact time of a head-on collision, pi / omega_d (contact-model.md "Derived numbers").
inline double contact_time(const HookeParams& p, double meff) {
  const double w0sq = p.kn / meff;
  return M_PI / std::sqrt(w0sq - 0.25 * p.gamma_n * p.gamma_n);
}

/// Normal coefficient of restitution exp(-gamma_n t_c / 2).
inline double restitution(const HookeParams& p, double meff) {
  return std::exp(-0.5 * p.gamma_n * contact_time(p, meff));
}

}  // namespace silodem
