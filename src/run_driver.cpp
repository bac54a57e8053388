#include "run_driver.hpp"

#include <algorithm>
#include <chrono>

#include "wall_clock.hpp"

namespace silodem {

RunSummary RunDriver::run(Step end_step, const std::atomic<bool>* stop) {
  RunSummary r;
  r.first_step = sim_.step_count();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto& o : observers_) o->on_start(sim_);
  const auto stopping = [&] { return stop && stop->load(std::memory_order_relaxed); };
  bool halt = false;
  // After every step: the observers, then whether the run goes on.
  const auto after_step = [&] {
    for (auto& o : observers_) {
      o->on_step(sim_);
      halt = halt || o->stop_requested();
    }
    return !halt && !stopping();
  };
  // A step after which no observer reads the state applies the next one's kick-drift ahead;
  // once a stop is asked for, every step ends whole.
  const auto reads = [&](Step s) {
    return stopping() || std::any_of(observers_.begin(), observers_.end(), [&](const auto& o) {
             return o->reads_state_after(sim_, s);
           });
  };
  while (sim_.step_count() < end_step) {
    if (stopping()) {
      r.stopped_early = true;
      r.stop_reason = "interrupted";
      break;
    }
    // Steps that fuse run in one parallel region, the observers between them on one thread.
    sim_.advance(end_step - sim_.step_count(), after_step, reads);
    if (halt) {
      r.stopped_early = true;
      r.stop_reason = "stopped by an observer";
      break;
    }
  }
  for (auto& o : observers_) o->on_end(sim_);
  r.last_step = sim_.step_count();
  r.wall_seconds = seconds_since(t0);
  return r;
}

}  // namespace silodem
