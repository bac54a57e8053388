#include "hash_logger.hpp"

#include <fmt/format.h>

#include "state_hash.hpp"

namespace silodem {

std::string HashLogger::line(const Simulation& sim) {
  return fmt::format("hash step={} {}", sim.step_count(),
                     hash_hex(state_hash(sim.store(), sim.list(), sim.step_count())));
}

void HashLogger::maybe_log(const Simulation& sim) {
  if (due(sim.step_count())) log_.file_only(line(sim));
}

}  // namespace silodem
