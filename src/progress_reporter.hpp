#pragma once
#include <chrono>
#include <functional>
#include <string>

#include "run_log.hpp"
#include "step_observer.hpp"

namespace silodem {

/// "1h02m", "3m27s", "12s".
std::string format_duration(double seconds);

/// Shows step, simulated time, steps/s, ETA and exits per orifice: a live \r line on a
/// terminal, and a plain line (terminal if not live, and log) every `every_seconds` of wall time.
class ProgressReporter : public StepObserver {
 public:
  /// exits_text: the exits per orifice so far, e.g. "small 12, large 40".
  ProgressReporter(RunLog& log, std::function<std::string()> exits_text, Step end_step,
                   double every_seconds);
  void on_start(const Simulation& sim) override;
  void on_step(const Simulation& sim) override;
  // The step, the time and the exit counts only.
  bool reads_state_after(const Simulation&, Step) const override { return false; }
  void on_end(const Simulation& sim) override;

 private:
  using Clock = std::chrono::steady_clock;
  std::string line(const Simulation& sim, Clock::time_point now);

  RunLog& log_;
  std::function<std::string()> exits_text_;
  Step end_step_;
  double every_;
  Clock::time_point start_, last_live_, last_plain_, window_t_;
  Step start_step_ = 0, window_step_ = 0;
  double rate_ = 0;  // steps per second over the last window
};

}  // namespace silodem
