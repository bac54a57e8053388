#pragma once
#include <cstdint>
#include <vector>

#include "simulation.hpp"

namespace silodem {

/// A change of state of an orifice.
struct JamEvent {
  enum class Kind { kJam, kUnjam };
  Kind kind;
  int orifice;
  Step step;        // when the new state began (a jam is backdated to the last exit)
  double time;
  double duration;  // of the state that just ended (flow before a jam, jam before an unjam)
  Step detected_step;  // when it was known (a jam: t_quiet after its start)
};

/// Per-orifice flowing/jammed state machine driven by exits: flowing -> jammed when no grain
/// has left for t_quiet (the jam starts at the last exit); jammed -> flowing at the next exit
/// (the flow starts at that exit). The first flow starts when the run starts.
class JamDetector {
 public:
  struct OrificeStats {
    bool jammed = false;
    double state_start = 0;     // time the current state began
    double last_exit = 0;       // time of the last exit (run start before any)
    Step last_exit_step = 0;
    std::int64_t exits = 0;
    std::vector<double> jam_durations, flow_durations;  // completed states only
  };

  JamDetector(double t_quiet, int orifices, Step start_step, double start_time);

  /// Feeds the exits of one step and the clock; returns the events that happened.
  std::vector<JamEvent> update(Step step, double time, const std::vector<ExitEvent>& exits);

  /// Whether update at this time, without exits, declares a jam.
  bool jam_due(double time) const;
  double t_quiet() const { return t_quiet_; }
  const std::vector<OrificeStats>& stats() const { return stats_; }

  /// State as flat arrays (for checkpoints) and back.
  void save(std::vector<double>& f64, std::vector<std::int64_t>& i64) const;
  void load(const std::vector<double>& f64, const std::vector<std::int64_t>& i64);

 private:
  double t_quiet_;
  std::vector<OrificeStats> stats_;
};

}  // namespace silodem
