#include "event_recorder.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "arch_finder.hpp"
#include "state_hash.hpp"

namespace silodem {

EventRecorder::EventRecorder(EventLog& log, const std::string& exits_csv, double t_quiet,
                             std::vector<int> tracked, std::vector<std::string> names,
                             Step start_step, double start_time)
    : log_(log),
      detector_(t_quiet, static_cast<int>(tracked.size()), start_step, start_time),
      tracked_(std::move(tracked)),
      names_(std::move(names)),
      exit_hash_(tracked_.size(), 0),
      exit_counts_(names_.size(), 0) {
  exits_.open(exits_csv, "step,time,orifice,id,x");
}

void EventRecorder::on_start(const Simulation& sim) {
  const Step step = sim.step_count();
  const std::uint64_t h = state_hash(sim.store(), sim.list(), step);
  for (std::size_t k = 0; k < exit_hash_.size(); ++k)
    if (detector_.stats()[k].last_exit_step == step) exit_hash_[k] = h;
}

void EventRecorder::on_step(const Simulation& sim) {
  const Step step = sim.step_count();
  const double time = sim.time();
  std::vector<ExitEvent> mine;
  for (const ExitEvent& e : sim.exits()) {
    exits_.row(fmt::format("{},{:.10g},{},{},{:.10g}", step, time, names_.at(e.orifice), e.id, e.x));
    ++exit_counts_.at(e.orifice);
    const auto it = std::find(tracked_.begin(), tracked_.end(), e.orifice);
    if (it != tracked_.end()) mine.push_back({e.id, static_cast<int>(it - tracked_.begin()), e.x});
  }
  std::uint64_t now_hash = 0;
  if (!mine.empty()) {
    now_hash = state_hash(sim.store(), sim.list(), step);
    for (const ExitEvent& e : mine) exit_hash_[e.orifice] = now_hash;
  }
  const std::vector<JamEvent> events = detector_.update(step, time, mine);
  for (const JamEvent& ev : events) {
    const int scene_orifice = tracked_[ev.orifice];
    const bool jam = ev.kind == JamEvent::Kind::kJam;
    nlohmann::json f;
    f["step"] = ev.step;
    f["time"] = ev.time;
    f["orifice"] = names_.at(scene_orifice);
    f["ended"] = jam ? "flow" : "jam";
    f["duration"] = ev.duration;
    f["hash"] = hash_hex(jam ? exit_hash_[ev.orifice] : now_hash);
    f["logged_step"] = step;
    f["logged_time"] = time;
    if (jam) f["arch"] = find_arch(sim, scene_orifice);
    if (pin_) f["checkpoint"] = pin_(ev.step);
    log_.write(jam ? "jam" : "unjam", std::move(f));
  }
}

Step EventRecorder::earliest_pending_step(Step now) const {
  Step s = now;
  for (const auto& st : detector_.stats())
    if (!st.jammed) s = std::min(s, st.last_exit_step);
  return s;
}

void EventRecorder::save_state(std::vector<double>& f64, std::vector<std::int64_t>& i64) const {
  detector_.save(f64, i64);
  i64.insert(i64.end(), exit_counts_.begin(), exit_counts_.end());
  for (std::uint64_t h : exit_hash_) i64.push_back(static_cast<std::int64_t>(h));
}

void EventRecorder::load_state(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) {
  const std::size_t tail = exit_counts_.size() + exit_hash_.size();
  if (i64.size() < tail) throw std::runtime_error("event recorder state: too few counters");
  const std::size_t n = i64.size() - tail;
  detector_.load(f64, std::vector<std::int64_t>(i64.begin(), i64.begin() + static_cast<long>(n)));
  for (std::size_t k = 0; k < exit_counts_.size(); ++k) exit_counts_[k] = i64[n + k];
  for (std::size_t k = 0; k < exit_hash_.size(); ++k)
    exit_hash_[k] = static_cast<std::uint64_t>(i64[n + exit_counts_.size() + k]);
}

std::string EventRecorder::exit_text() const {
  std::string s;
  for (std::size_t k = 0; k < exit_counts_.size(); ++k)
    s += fmt::format("{}{} {}", k ? ", " : "", names_[k], exit_counts_[k]);
  return s.empty() ? "none" : s;
}

}  // namespace silodem
