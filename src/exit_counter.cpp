#include "exit_counter.hpp"

#include <fmt/format.h>

namespace silodem {

ExitCounter::ExitCounter(std::vector<std::string> names)
    : names_(std::move(names)), counts_(names_.size(), 0) {}

void ExitCounter::on_step(const Simulation& sim) {
  for (const ExitEvent& e : sim.exits())
    if (e.orifice >= 0 && e.orifice < static_cast<int>(counts_.size())) ++counts_[e.orifice];
}

std::string ExitCounter::text() const {
  std::string s;
  for (std::size_t k = 0; k < counts_.size(); ++k)
    s += fmt::format("{}{} {}", k ? ", " : "", names_[k], counts_[k]);
  return s.empty() ? "none" : s;
}

}  // namespace silodem
