#include "pair_forces.hpp"

namespace silodem {

namespace {

template <bool UpdateHistory>
void block_pairs(ParticleStore& s, NeighborList& list, const HookeParams& p, int b) {
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict m = s.mass.data();
  const double* __restrict im = s.inv_mass.data();
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  const Index* __restrict partner = list.partner.data();
  double* __restrict hx = list.hist_x.data();
  double* __restrict hy = list.hist_y.data();
  for (Index row = list.block_row_begin[b]; row < list.block_row_begin[b + 1]; ++row) {
    const Index k0 = list.row_begin[row], k1 = list.row_begin[row + 1];
    if (k0 == k1) continue;
    const Index i = list.owner[row];
    const double xi = x[i], yi = y[i], vxi = vx[i], vyi = vy[i], Ri = rad[i], wRi = Ri * w[i];
    const double mi = m[i];
    const bool frozen_i = im[i] == 0.0;
    double fxi = 0, fyi = 0, ti = 0;
    for (Index k = k0; k < k1; ++k) {
      const Index j = partner[k];
      const double dx = xi - x[j], dy = yi - y[j];
      const double rsq = dx * dx + dy * dy;
      const double radsum = Ri + rad[j];
      // Apart (touching exactly is no contact): the pair's history is zeroed.
      if (rsq >= radsum * radsum) {
        hx[k] = 0.0;
        hy[k] = 0.0;
        continue;
      }
      const double mj = m[j];
      // LAMMPS's effective mass: a frozen partner counts as infinitely heavy.
      const double meff = frozen_i ? mj : (im[j] == 0.0 ? mi : mi * mj / (mi + mj));
      const double Rj = rad[j];
      const ContactResult c = hooke_history_contact<UpdateHistory>(
          p, dx, dy, rsq, radsum, vxi - vx[j], vyi - vy[j], wRi + Rj * w[j], meff, hx[k], hy[k]);
      fxi += c.fx;
      fyi += c.fy;
      ti -= Ri * c.tor;
      fx[j] -= c.fx;
      fy[j] -= c.fy;
      tq[j] -= Rj * c.tor;
    }
    fx[i] += fxi;
    fy[i] += fyi;
    tq[i] += ti;
  }
}

template <bool UpdateHistory>
void all_colours(ParticleStore& s, NeighborList& list, const HookeParams& p) {
  for (const auto& blocks : list.colour_blocks) {
    const int nb = static_cast<int>(blocks.size());
    // The implicit barrier at the end of the loop separates the colours.
#pragma omp for schedule(dynamic, 1)
    for (int q = 0; q < nb; ++q) block_pairs<UpdateHistory>(s, list, p, blocks[q]);
  }
}

}  // namespace

void accumulate_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p,
                            bool update_history) {
  if (update_history)
    all_colours<true>(s, list, p);
  else
    all_colours<false>(s, list, p);
}

}  // namespace silodem
