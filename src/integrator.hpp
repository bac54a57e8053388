#pragma once
#include "hooke_history.hpp"
#include "particle_store.hpp"
#include "scene_geometry.hpp"

namespace silodem {

/// What the first half-step saw, for the rebuild decision and the exit check.
struct DriftReport {
  double max_disp_sq = 0;  // largest squared displacement since the last list build
  long below_floor = 0;    // mobile grains whose centre is below the floor line
};

/// First half of velocity Verlet (nve/sphere): v += dt/2 f/m, x += dt v, w += dt/2 t/I;
/// then zero f and t for the next accumulation. Frozen particles have 1/m = 1/I = 0.
DriftReport kick_drift(ParticleStore& s, double dt, double floor_y);

/// Gravity, side walls and analytic floor (in LAMMPS's order: after the pair forces), then,
/// if `kick`, the second half-kick v += dt/2 f/m, w += dt/2 t/I.
void external_forces_and_kick(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                              bool update_history, bool kick);

}  // namespace silodem
