#pragma once
#include "hooke_history.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"

namespace silodem {

/// Grain-grain forces, colour by colour, blocks of a colour in parallel, pairs of a block in
/// list order: each particle's sum has the same order for any thread count. Adds to fx, fy,
/// torque; updates the list's history (zeroed for listed pairs that are apart).
/// Call inside an OpenMP parallel region (or outside one, for a serial pass).
void accumulate_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p,
                            bool update_history);

/// The pairs of one block alone, on the calling thread (the fused step's unit of work).
void block_pair_forces(ParticleStore& s, NeighborList& list, const HookeParams& p, int block,
                       bool update_history);

}  // namespace silodem
