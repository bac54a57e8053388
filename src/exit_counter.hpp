#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "step_observer.hpp"

namespace silodem {

/// Counts the grains that leave through each orifice (Simulation::exits per orifice index).
class ExitCounter : public StepObserver {
 public:
  /// names[k]: how orifice k is called in progress lines and the summary.
  explicit ExitCounter(std::vector<std::string> names);
  void on_step(const Simulation& sim) override;

  const std::vector<std::int64_t>& counts() const { return counts_; }
  const std::vector<std::string>& names() const { return names_; }
  /// "small 12, large 40".
  std::string text() const;

 private:
  std::vector<std::string> names_;
  std::vector<std::int64_t> counts_;
};

}  // namespace silodem
