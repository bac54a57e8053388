#pragma once
#include "run_log.hpp"
#include "step_observer.hpp"

namespace silodem {

/// Writes `hash step=N <16 hex>` (state_hash) into the log every `every` steps.
class HashLogger : public StepObserver {
 public:
  HashLogger(RunLog& log, Step every) : log_(log), every_(every) {}
  void on_start(const Simulation& sim) override { maybe_log(sim); }
  void on_step(const Simulation& sim) override { maybe_log(sim); }
  bool reads_state_after(const Simulation&, Step s) const override { return due(s); }

  /// The line for the current state.
  static std::string line(const Simulation& sim);

 private:
  bool due(Step s) const { return every_ > 0 && s % every_ == 0; }
  void maybe_log(const Simulation& sim);

  RunLog& log_;
  Step every_;
};

}  // namespace silodem
