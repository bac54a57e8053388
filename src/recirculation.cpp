#include "recirculation.hpp"

#include <algorithm>
#include <cmath>

#include "wall_forces.hpp"

namespace silodem {

namespace {

/// Which particles touch another particle (a listed pair closer than R_i + R_j, as the force
/// pass decides) or the analytic floor. Grains in free fall touch nothing: above all the ones
/// just poured.
std::vector<std::uint8_t> touching_something(const ParticleStore& s, const NeighborList& list,
                                             const SceneGeometry& scene) {
  std::vector<std::uint8_t> touching(s.size(), 0);
  for (std::size_t k = 0; k < list.num_pairs(); ++k)
    if (list.touches(k, s)) touching[list.pair_owner[k]] = touching[list.partner[k]] = 1;
  if (scene.floor && scene.floor_model == FloorModel::kAnalytic)
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!s.frozen[i] && touches_analytic_floor(scene, s.x[i], s.y[i], s.radius[i]))
        touching[i] = 1;
  return touching;
}

/// Highest top of the pile's grains (those touching something) whose x range overlaps the
/// column of a grain of radius R at x. Grains in the air do not count: otherwise each grain
/// poured into a column lands above the one poured before it, still falling, and the poured
/// grains climb without bound while the silo empties.
double local_surface(const ParticleStore& s, const std::vector<std::uint8_t>& in_pile, double x,
                     double R, double floor_top, double taken_below, Index self) {
  double top = floor_top;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (static_cast<Index>(k) == self || s.frozen[k] || !in_pile[k] || s.y[k] < taken_below)
      continue;
    if (std::abs(s.x[k] - x) < R + s.radius[k]) top = std::max(top, s.y[k] + s.radius[k]);
  }
  return top;
}

bool overlaps_any(const ParticleStore& s, double x, double y, double R, Index self) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (static_cast<Index>(k) == self) continue;
    const double dx = s.x[k] - x, dy = s.y[k] - y, c = R + s.radius[k];
    if (dx * dx + dy * dy < c * c) return true;
  }
  return false;
}

/// Zeroes every list entry that involves particle i (its old contacts are gone).
void clear_pair_history(NeighborList& list, Index i) {
  for (std::size_t row = 0; row < list.num_rows(); ++row) {
    const bool own = list.owner[row] == i;
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k)
      if (own || list.partner[k] == i) list.hist_x[k] = list.hist_y[k] = 0.0;
  }
}

}  // namespace

std::vector<ParticleId> Recirculator::apply(ParticleStore& s, NeighborList& list,
                                            const SceneGeometry& scene,
                                            const RecirculationParams& p) const {
  std::vector<ParticleId> placed;
  // Without a floor nothing leaves through an orifice: nothing to put back.
  if (!p.enabled || !scene.floor) return placed;
  const double taken_below = scene.floor_y - p.depth;
  std::vector<std::pair<ParticleId, Index>> due;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!s.frozen[i] && s.y[i] < taken_below) due.emplace_back(s.id[i], static_cast<Index>(i));
  std::sort(due.begin(), due.end());
  if (due.empty()) return placed;
  // Contacts before any grain moves; a grain put back touches nothing, so it is not pile.
  const std::vector<std::uint8_t> in_pile = touching_something(s, list, scene);
  for (const auto& [id, i] : due) {
    const double R = s.radius[i];
    const double x = std::clamp(s.x[i], R, scene.width - R);
    double y = local_surface(s, in_pile, x, R, scene.floor_surface(), taken_below, i) + p.lift + R;
    while (overlaps_any(s, x, y, R, i)) y += R;
    s.x[i] = x;
    s.y[i] = y;
    s.vx[i] = s.vy[i] = s.omega[i] = 0.0;
    s.fx[i] = s.fy[i] = s.torque[i] = 0.0;
    s.wall_sx[i] = s.wall_sy[i] = s.floor_sx[i] = s.floor_sy[i] = 0.0;
    s.exited[i] = 0;
    clear_pair_history(list, i);
    placed.push_back(id);
  }
  return placed;
}

}  // namespace silodem
