#pragma once
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "event_log.hpp"
#include "stateful.hpp"
#include "step_observer.hpp"

namespace silodem {

/// Writes the rolling checkpoints of a run (every `every` steps, at the start and at the end,
/// including an end by signal) into dir, keeps the newest `keep` of them plus every one an
/// event refers to, and never deletes the newest one at or before the earliest step a future
/// event can refer to. Each checkpoint carries the state of the Stateful observers.
class Checkpointer : public StepObserver {
 public:
  struct Identity {
    std::uint64_t seed = 0, config_hash = 0;
    std::string config_toml;
  };

  Checkpointer(std::string dir, Step every, int keep, Identity id, EventLog& log,
               std::vector<Stateful*> sources);

  /// Earliest step a future event can refer to (from the event recorder).
  void set_pending_step(std::function<Step(Step)> pending) { pending_ = std::move(pending); }
  /// Checkpoints referred to by earlier events (on resume).
  void keep_forever(const std::string& file) { pinned_.insert(file); }
  /// Adopts an existing checkpoint (the one a run resumed from); later ones are renamed
  /// to *.refused.
  void adopt(Step step);

  void on_start(const Simulation& sim) override;
  void on_step(const Simulation& sim) override;
  bool reads_state_after(const Simulation&, Step s) const override { return due(s); }
  void on_end(const Simulation& sim) override;

  /// File name (in dir) of the newest checkpoint at or before step, kept forever.
  std::string pin_newest_before(Step step);
  const std::string& dir() const { return dir_; }

 private:
  bool due(Step s) const { return every_ > 0 && s % every_ == 0; }
  void write(const Simulation& sim);
  void prune(Step now);

  std::string dir_;
  Step every_;
  int keep_;
  Identity id_;
  EventLog& log_;
  std::vector<Stateful*> sources_;
  std::function<Step(Step)> pending_;
  std::vector<Step> written_;   // steps of the checkpoints on disk, ascending
  std::set<std::string> pinned_;
  Step last_written_ = -1;
};

/// Copies the observers' states into / out of a checkpoint's extra blobs.
void save_observer_states(CheckpointData& d, const std::vector<Stateful*>& sources);
void load_observer_states(const CheckpointData& d, const std::vector<Stateful*>& sources);

}  // namespace silodem
