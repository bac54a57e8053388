#pragma once
#include <functional>
#include <string>
#include <vector>

#include "csv_log.hpp"
#include "event_log.hpp"
#include "jam_detector.hpp"
#include "stateful.hpp"
#include "step_observer.hpp"

namespace silodem {

/// Detects jams and unjams online and logs them: every exit of every orifice goes to
/// exits.csv; the tracked orifices (the small one, or all) feed a JamDetector whose events go
/// to events.jsonl with the state hash at the event's step (remembered at each exit, since a
/// jam is backdated to its last exit), the arch's grain ids (for a jam) and the checkpoint to
/// replay it from.
class EventRecorder : public StepObserver, public Stateful {
 public:
  /// Returns the file name of the newest checkpoint at or before a step, and keeps it.
  using CheckpointPin = std::function<std::string(Step)>;

  EventRecorder(EventLog& log, const std::string& exits_csv, double t_quiet,
                std::vector<int> tracked, std::vector<std::string> names, Step start_step,
                double start_time);
  void set_checkpoint_pin(CheckpointPin pin) { pin_ = std::move(pin); }

  void on_step(const Simulation& sim) override;
  /// A jam before any exit is backdated to the run's start: remember that state's hash.
  void on_start(const Simulation& sim) override;
  /// The state is read on exits (its hash) and when a jam is declared (the arch).
  bool reads_state_after(const Simulation& sim, Step s) const override {
    return detector_.jam_due(sim.time_at(s));
  }

  const JamDetector& detector() const { return detector_; }
  /// Exits of every scene orifice since the run started.
  const std::vector<std::int64_t>& exit_counts() const { return exit_counts_; }
  /// The exit counts as text, "small 12, large 40" (restored with the rest on a resume).
  std::string exit_text() const;
  const std::vector<int>& tracked() const { return tracked_; }
  const std::vector<std::string>& names() const { return names_; }
  /// Earliest step a future event can refer to (the last exit of a flowing tracked orifice).
  Step earliest_pending_step(Step now) const;

  std::string state_name() const override { return "event_recorder"; }
  void save_state(std::vector<double>& f64, std::vector<std::int64_t>& i64) const override;
  void load_state(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) override;

 private:
  EventLog& log_;
  CsvLog exits_;
  JamDetector detector_;
  std::vector<int> tracked_;        // scene orifice index of each detector slot
  std::vector<std::string> names_;  // name of each scene orifice
  std::vector<std::uint64_t> exit_hash_;  // state hash at the last exit of each slot
  std::vector<std::int64_t> exit_counts_;  // per scene orifice
  CheckpointPin pin_;
};

}  // namespace silodem
