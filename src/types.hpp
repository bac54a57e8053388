#pragma once
#include <cstdint>

namespace silodem {

/// Storage index of a particle (changes on every re-sort).
using Index = std::int32_t;
/// Permanent particle identity (never changes; keys output and contact history).
using ParticleId = std::int64_t;

/// Time step counter.
using Step = std::int64_t;

}  // namespace silodem
