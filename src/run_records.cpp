#include "run_records.hpp"

#include "atomic_file.hpp"

#include <omp.h>
#include <xxhash.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "csv_log.hpp"
#include "dump_writer.hpp"
#include "jam_summary.hpp"
#include "state_hash.hpp"

namespace silodem {

namespace fs = std::filesystem;

std::vector<std::string> orifice_names(const Config& c) {
  std::vector<std::string> n{"small"};
  if (c.orifices().size() > 1) n.push_back("large");
  return n;
}

std::uint64_t RunRecords::config_hash(const std::string& config_toml) {
  // Comment lines (such as where the config was read from) do not change the run.
  std::string canonical;
  std::size_t a = 0;
  while (a < config_toml.size()) {
    std::size_t b = config_toml.find('\n', a);
    if (b == std::string::npos) b = config_toml.size();
    const std::string line = config_toml.substr(a, b - a);
    if (line.rfind('#', 0) != 0) canonical += line + "\n";
    a = b + 1;
  }
  return XXH3_64bits(canonical.data(), canonical.size());
}

RunRecords::RunRecords(const Config& c, const RunDirectory& dir, std::string config_toml)
    : c_(c), dir_(dir), config_toml_(std::move(config_toml)) {}

void RunRecords::add_recorders(RunDriver& d, const Simulation& sim) {
  if (!events_.is_open()) events_.open(dir_.file(RunDirectory::kEventsFile).string(), 0);
  std::vector<int> tracked{0};
  if (c_.jam.all_orifices)
    for (int k = 1; k < static_cast<int>(c_.orifices().size()); ++k) tracked.push_back(k);
  recorder_ = &d.emplace<EventRecorder>(events_, dir_.file(RunDirectory::kExitsFile).string(),
                                        c_.jam.t_quiet, tracked, orifice_names(c_),
                                        sim.step_count(), sim.time());
  probe_ = &d.emplace<ProbeRecorder>(dir_.file(RunDirectory::kProbeFile).string(),
                                     c_.silo.small_centre, c_.silo.floor_y + c_.probe.height,
                                     c_.probe.box, c_.probe.interval);
}

void RunRecords::add_checkpointer(RunDriver& d) {
  const Step every =
      c_.checkpoint.every > 0 ? std::max<Step>(1, std::llround(c_.checkpoint.every / c_.contact.dt)) : 0;
  Checkpointer::Identity id{c_.seed, config_hash(config_toml_), config_toml_};
  checkpointer_ = &d.emplace<Checkpointer>(dir_.file(RunDirectory::kCheckpointDir).string(), every,
                                           c_.checkpoint.keep, id, events_,
                                           std::vector<Stateful*>{recorder_, probe_});
  recorder_->set_checkpoint_pin([this](Step s) { return checkpointer_->pin_newest_before(s); });
  checkpointer_->set_pending_step([this](Step now) { return recorder_->earliest_pending_step(now); });
  if (resumed_step_) {
    checkpointer_->adopt(*resumed_step_);
    for (const auto& e : read_event_log(dir_.file(RunDirectory::kEventsFile).string()))
      if (e.contains("checkpoint") && e["checkpoint"].is_string())
        checkpointer_->keep_forever(e["checkpoint"].get<std::string>());
  }
}

void RunRecords::resume_from(const CheckpointData& ckpt) {
  const Step s = ckpt.step;
  resumed_step_ = s;
  const std::string events = dir_.file(RunDirectory::kEventsFile).string();
  long next = 0;
  if (fs::exists(events)) next = truncate_event_log(events, s);
  events_.open(events, next);
  truncate_csv_after(dir_.file(RunDirectory::kExitsFile).string(), s);
  truncate_csv_after(dir_.file(RunDirectory::kProbeFile).string(), s);
  truncate_dump_from(dir_.file(RunDirectory::kDumpFile).string(), s);
}

nlohmann::json RunRecords::write_summary(const Simulation& sim, bool interrupted) {
  nlohmann::json s =
      jam_summary(*recorder_, 0.0, sim.time(), sim.step_count(),
                  dir_.file(RunDirectory::kEventsFile).string(),
                  dir_.file(RunDirectory::kProbeFile).string(), interrupted);
  s["state_hash"] = hash_hex(state_hash(sim.store(), sim.list(), sim.step_count()));
  write_file_atomically(dir_.file(RunDirectory::kSummaryFile).string(), s.dump(2) + "\n");
  return s;
}

}  // namespace silodem
