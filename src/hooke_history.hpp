#pragma once
#include <cmath>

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
  double fx, fy;   // force on i (j receives the opposite)
  double tor;      // n x F_t / r * r = (dx fsy - dy fsx) / r; torques are t -= R * tor
};

/// Hookean spring-dashpot with Coulomb-limited tangential history (contact-model.md steps 2-9).
///
/// dx, dy: centre of i minus centre (or contact point) of j; rsq = dx^2 + dy^2 (> 0);
/// radsum: R_i + R_j for grains, R_i for a wall; vrx, vry: v_i - v_j; wsum: R_i w_i + R_j w_j;
/// meff: effective mass; sx, sy: history, updated in place. UpdateHistory is false only for the
/// first (setup) evaluation of a run.
template <bool UpdateHistory>
inline ContactResult hooke_history_contact(const HookeParams& p, double dx, double dy, double rsq,
                                           double radsum, double vrx, double vry, double wsum,
                                           double meff, double& sx, double& sy) {
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = 1.0 / rsq;
  // Normal.
  const double vnnr = vrx * dx + vry * dy;
  const double vnx = dx * vnnr * rsqinv;
  const double vny = dy * vnnr * rsqinv;
  const double damp = meff * p.gamma_n * vnnr * rsqinv;
  const double ccel = p.kn * (radsum - r) * rinv - damp;
  // Relative tangential velocity at the contact, with the rolling term.
  const double wr = wsum * rinv;
  const double vtrx = (vrx - vnx) + dy * wr;
  const double vtry = (vry - vny) - dx * wr;
  // History.
  if constexpr (UpdateHistory) {
    sx += vtrx * p.dt;
    sy += vtry * p.dt;
  }
  const double shrmag2 = sx * sx + sy * sy;
  if constexpr (UpdateHistory) {
    const double rsht = (sx * dx + sy * dy) * rsqinv;
    sx -= rsht * dx;
    sy -= rsht * dy;
  }
  // Trial tangential force.
  const double gtm = meff * p.gamma_t;
  double fsx = -(p.kt * sx + gtm * vtrx);
  double fsy = -(p.kt * sy + gtm * vtry);
  // Coulomb limit (damping included in the normal force).
  const double fn = p.mu * std::fabs(ccel * r);
  const double fs2 = fsx * fsx + fsy * fsy;
  if (fs2 > fn * fn) {
    if (shrmag2 != 0.0) {
      const double ratio = fn / std::sqrt(fs2);
      const double ax = gtm * vtrx / p.kt;
      const double ay = gtm * vtry / p.kt;
      sx = ratio * (sx + ax) - ax;
      sy = ratio * (sy + ay) - ay;
      fsx *= ratio;
      fsy *= ratio;
    } else {
      fsx = 0.0;
      fsy = 0.0;
    }
  }
  return {dx * ccel + fsx, dy * ccel + fsy, rinv * (dx * fsy - dy * fsx)};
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
