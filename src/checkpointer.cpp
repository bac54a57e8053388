#include "checkpointer.hpp"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "state_hash.hpp"

namespace silodem {

namespace fs = std::filesystem;

void save_observer_states(CheckpointData& d, const std::vector<Stateful*>& sources) {
  for (const Stateful* s : sources) {
    std::vector<double> f;
    std::vector<std::int64_t> i;
    s->save_state(f, i);
    d.extra_f64[s->state_name()] = std::move(f);
    d.extra_i64[s->state_name()] = std::move(i);
  }
}

void load_observer_states(const CheckpointData& d, const std::vector<Stateful*>& sources) {
  for (Stateful* s : sources) {
    const auto f = d.extra_f64.find(s->state_name());
    const auto i = d.extra_i64.find(s->state_name());
    if (f == d.extra_f64.end() || i == d.extra_i64.end())
      throw CheckpointError(fmt::format("{}: no saved state for '{}'", d.source, s->state_name()));
    s->load_state(f->second, i->second);
  }
}

Checkpointer::Checkpointer(std::string dir, Step every, int keep, Identity id, EventLog& log,
                           std::vector<Stateful*> sources)
    : dir_(std::move(dir)), every_(every), keep_(keep), id_(std::move(id)), log_(log),
      sources_(std::move(sources)) {
  fs::create_directories(dir_);
  for (const std::string& p : list_checkpoints(dir_)) {
    // Steps of checkpoints already on disk (a resumed run): from the file name.
    const std::string name = fs::path(p).stem().string();
    written_.push_back(std::stoll(name.substr(name.find('-') + 1)));
  }
  std::sort(written_.begin(), written_.end());
}

void Checkpointer::adopt(Step step) {
  last_written_ = step;
  // Checkpoints past the resume point are from the abandoned stretch (the resume skipped them
  // as unreadable): set them aside so no event can name them; the run rewrites its own.
  std::vector<Step> kept;
  for (Step s : written_) {
    if (s <= step) {
      kept.push_back(s);
      continue;
    }
    const std::string p = checkpoint_path(dir_, s);
    std::error_code ec;
    fs::rename(p, p + ".refused", ec);
  }
  written_ = kept;
}

void Checkpointer::on_start(const Simulation& sim) {
  if (last_written_ != sim.step_count()) write(sim);
}

void Checkpointer::on_step(const Simulation& sim) {
  if (due(sim.step_count())) write(sim);
}

void Checkpointer::on_end(const Simulation& sim) {
  if (last_written_ != sim.step_count()) write(sim);
}

void Checkpointer::write(const Simulation& sim) {
  CheckpointData d = capture_checkpoint(sim, id_.seed, id_.config_hash, id_.config_toml);
  save_observer_states(d, sources_);
  const std::string path = checkpoint_path(dir_, sim.step_count());
  write_checkpoint(path, d);
  const Step step = sim.step_count();
  if (std::find(written_.begin(), written_.end(), step) == written_.end()) written_.push_back(step);
  std::sort(written_.begin(), written_.end());
  last_written_ = step;
  nlohmann::json f;
  f["step"] = step;
  f["time"] = sim.time();
  f["file"] = fs::path(path).filename().string();
  f["hash"] = hash_hex(d.state_hash);
  f["logged_step"] = step;
  log_.write("checkpoint", std::move(f));
  prune(step);
}

std::string Checkpointer::pin_newest_before(Step step) {
  Step best = -1;
  for (Step s : written_)
    if (s <= step) best = s;
  if (best < 0) return "";
  const std::string name = fs::path(checkpoint_path(dir_, best)).filename().string();
  pinned_.insert(name);
  return name;
}

void Checkpointer::prune(Step now) {
  // Protect the newest checkpoint at or before the earliest step a future event can name.
  const Step pending = pending_ ? pending_(now) : now;
  Step protect = -1;
  for (Step s : written_)
    if (s <= pending) protect = s;
  std::vector<Step> rolling;
  for (Step s : written_) {
    const std::string name = fs::path(checkpoint_path(dir_, s)).filename().string();
    if (!pinned_.count(name) && s != protect) rolling.push_back(s);
  }
  const std::size_t keep = static_cast<std::size_t>(std::max(keep_, 1));
  if (rolling.size() <= keep) return;
  for (std::size_t k = 0; k + keep < rolling.size(); ++k) {
    std::error_code ec;
    fs::remove(checkpoint_path(dir_, rolling[k]), ec);
    written_.erase(std::find(written_.begin(), written_.end(), rolling[k]));
  }
}

}  // namespace silodem
