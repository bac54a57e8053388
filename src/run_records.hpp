#pragma once
#include <memory>
#include <optional>
#include <string>

#include "checkpoint.hpp"
#include "checkpointer.hpp"
#include "config.hpp"
#include "event_log.hpp"
#include "event_recorder.hpp"
#include "probe_recorder.hpp"
#include "run_directory.hpp"
#include "run_driver.hpp"

namespace silodem {

/// The jamming records of a run directory: events.jsonl, exits.csv, probe.csv, checkpoints/
/// and summary.json, wired into a RunDriver; also restores them for a resumed run.
class RunRecords {
 public:
  RunRecords(const Config& c, const RunDirectory& dir, std::string config_toml);

  /// Adds the event and probe recorders (call before the hash, dump and progress observers).
  void add_recorders(RunDriver& d, const Simulation& sim);
  /// Adds the checkpointer (call after the observers whose state it saves).
  void add_checkpointer(RunDriver& d);
  /// For a resumed run: trims every record to the checkpoint's step, restores the
  /// observers' states and keeps the checkpoints earlier events refer to.
  void resume_from(const CheckpointData& ckpt);

  EventLog& events() { return events_; }
  const EventRecorder& recorder() const { return *recorder_; }
  EventRecorder* recorder() { return recorder_; }
  ProbeRecorder* probe() { return probe_; }
  /// Writes summary.json (atomically) and returns it.
  nlohmann::json write_summary(const Simulation& sim, bool interrupted);

  /// XXH3 of the resolved config text without its comment lines (identifies the config in
  /// events and checkpoints).
  static std::uint64_t config_hash(const std::string& config_toml);

 private:
  const Config& c_;
  const RunDirectory& dir_;
  std::string config_toml_;
  EventLog events_;
  EventRecorder* recorder_ = nullptr;
  ProbeRecorder* probe_ = nullptr;
  Checkpointer* checkpointer_ = nullptr;
  std::optional<Step> resumed_step_;
};

/// Names of the orifices in the scene's order (the small one first).
std::vector<std::string> orifice_names(const Config& c);

}  // namespace silodem
