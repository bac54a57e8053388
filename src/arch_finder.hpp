#pragma once
#include <vector>

#include "simulation.hpp"

namespace silodem {

/// The grains of the arch that blocks an orifice: the shortest chain of touching grains
/// (fewest grains; ties broken by lower height, then id) from a grain resting on the floor
/// left of the opening to one resting on the floor right of it, among grains within 1.5 d of
/// the span horizontally and within span width + 2 d of the floor. Empty if none spans it.
std::vector<ParticleId> find_arch(const Simulation& sim, int orifice);

}  // namespace silodem
