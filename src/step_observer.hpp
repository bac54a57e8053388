#pragma once
#include "simulation.hpp"

namespace silodem {

/// Watches a run step by step (exit counts, hashes, dumps, progress; later jams, probes,
/// checkpoints and event logs) without being part of the time-stepping loop.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// Once, after setup, with the state at the first step of the run.
  virtual void on_start(const Simulation&) {}
  /// After every step. Between fused steps it runs inside the step's parallel region, on one
  /// thread while the others wait: it must not call team functions (team_loop.hpp) itself.
  virtual void on_step(const Simulation& sim) = 0;
  /// Once, after the last step (also after an interrupt).
  virtual void on_end(const Simulation&) {}
  /// Whether on_step after the step that ends at step_count() == s reads the state
  /// (store()). When no observer does, that step may apply the next one's kick-drift ahead
  /// (Simulation::run_fused); on_step may then read anything but the store. A step with
  /// exits (Simulation::exits()) never does, so a state read on exits needs no answer here.
  virtual bool reads_state_after(const Simulation&, Step) const { return true; }
  /// True to end the run after the current step (checked after on_step).
  virtual bool stop_requested() const { return false; }
};

}  // namespace silodem
