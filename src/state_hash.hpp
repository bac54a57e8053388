#pragma once
#include <cstdint>
#include <string>

#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "types.hpp"

namespace silodem {

/// 64-bit XXH3 hash of the whole dynamical state, in id order: per particle id, position,
/// velocity, spin, wall and floor histories and storage index; then every listed pair with
/// nonzero history as (id_i, id_j, s) with id_i < id_j; then the step.
std::uint64_t state_hash(const ParticleStore& s, const NeighborList& list, Step step);

/// The hash as 16 hex digits.
std::string hash_hex(std::uint64_t h);

}  // namespace silodem
