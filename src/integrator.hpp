#pragma once
#include <span>

#include "hooke_history.hpp"
#include "particle_store.hpp"
#include "scene_geometry.hpp"
#include "types.hpp"

namespace silodem {

/// What the first half-step saw, for the rebuild decision and the exit check.
struct DriftReport {
  double max_disp_sq = 0;  // largest squared displacement since the last list build
  long below_floor = 0;    // particles whose centre is below the floor line
};

/// First half of velocity Verlet (nve/sphere): v += dt/2 f/m, x += dt v, w += dt/2 t/I;
/// then zero f and t for the next accumulation. Frozen particles have 1/m = 1/I = 0.
DriftReport kick_drift(ParticleStore& s, double dt, double floor_y);

/// Side walls and analytic floor for the candidate grains (those that can touch them before
/// the next list build). Team function: call from every thread of a parallel region.
void flat_wall_forces(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                      std::span<const Index> wall_candidates,
                      std::span<const Index> floor_candidates, bool update_history);

/// Gravity on every mobile grain, then, if `kick`, v += dt/2 f/m, w += dt/2 t/I.
/// Team function.
void gravity_and_kick(ParticleStore& s, const SceneGeometry& scene, double dt, bool kick);

}  // namespace silodem
