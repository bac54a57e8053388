#pragma once
#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "simulation.hpp"
#include "step_observer.hpp"

namespace silodem {

/// How a call of RunDriver::run ended.
struct RunSummary {
  Step first_step = 0, last_step = 0;
  double wall_seconds = 0;
  bool stopped_early = false;  // by the stop flag or an observer
  std::string stop_reason;
};

/// The run loop: steps a set-up (or restored) Simulation and calls the observers in the order
/// they were added - on_start once, on_step after every step, on_end once.
class RunDriver {
 public:
  explicit RunDriver(Simulation& sim) : sim_(sim) {}

  /// Adds an observer; the driver owns it and returns it for later inspection.
  template <class T, class... Args>
  T& emplace(Args&&... args) {
    auto p = std::make_unique<T>(std::forward<Args>(args)...);
    T& ref = *p;
    observers_.push_back(std::move(p));
    return ref;
  }

  /// Steps until step_count() == end_step, or earlier when *stop becomes true (checked every
  /// step, e.g. set by a signal handler) or an observer asks to stop.
  RunSummary run(Step end_step, const std::atomic<bool>* stop = nullptr);

 private:
  Simulation& sim_;
  std::vector<std::unique_ptr<StepObserver>> observers_;
};

}  // namespace silodem
