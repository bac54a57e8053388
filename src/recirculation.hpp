#pragma once
#include <vector>

#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "scene_geometry.hpp"

namespace silodem {

/// Recirculation rule: a grain whose centre has fallen `depth` below the floor line is put
/// back at the same x (kept R away from the walls), with its lowest point `lift` above the
/// local free surface (the highest top y_k + R_k of the pile's grains whose x overlaps the
/// column [x - R - R_k, x + R + R_k]; the pile is the grains that touch another particle or
/// the floor, so grains still falling from an earlier pour do not count); if it would still
/// overlap a grain it is raised by R until it does not. Velocity, spin and all its histories are
/// zeroed. Grains are treated in id order, each seeing those put back before it, so the grain count
/// never changes.
struct RecirculationParams {
  bool enabled = true;
  double depth = 1.5;
  double lift = 2.0;
};

/// Applies the recirculation rule.
class Recirculator {
 public:
  /// Reinserts every due grain; returns their ids in the order they were placed.
  std::vector<ParticleId> apply(ParticleStore& s, NeighborList& list, const SceneGeometry& scene,
                                const RecirculationParams& p) const;
};

}  // namespace silodem
