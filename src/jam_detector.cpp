#include "jam_detector.hpp"

#include <algorithm>
#include <stdexcept>

namespace silodem {

JamDetector::JamDetector(double t_quiet, int orifices, Step start_step, double start_time)
    : t_quiet_(t_quiet), stats_(static_cast<std::size_t>(orifices)) {
  for (auto& s : stats_) {
    s.state_start = start_time;
    s.last_exit = start_time;
    s.last_exit_step = start_step;
  }
}

namespace {

/// The flow of an orifice that has seen no exit for t_quiet has jammed.
bool quiet_for(const JamDetector::OrificeStats& s, double time, double t_quiet) {
  return !s.jammed && !(time - s.last_exit < t_quiet);
}

}  // namespace

bool JamDetector::jam_due(double time) const {
  return std::any_of(stats_.begin(), stats_.end(),
                     [&](const OrificeStats& s) { return quiet_for(s, time, t_quiet_); });
}

std::vector<JamEvent> JamDetector::update(Step step, double time,
                                          const std::vector<ExitEvent>& exits) {
  std::vector<JamEvent> events;
  for (const ExitEvent& e : exits) {
    if (e.orifice < 0 || e.orifice >= static_cast<int>(stats_.size())) continue;
    OrificeStats& s = stats_[e.orifice];
    if (s.jammed) {
      // Unjam: the jam ends and a flow starts at this exit.
      const double d = time - s.state_start;
      s.jam_durations.push_back(d);
      events.push_back({JamEvent::Kind::kUnjam, e.orifice, step, time, d, step});
      s.jammed = false;
      s.state_start = time;
    }
    s.last_exit = time;
    s.last_exit_step = step;
    ++s.exits;
  }
  for (int k = 0; k < static_cast<int>(stats_.size()); ++k) {
    OrificeStats& s = stats_[k];
    if (!quiet_for(s, time, t_quiet_)) continue;
    // Jam, backdated to the last exit: the flow ended there.
    const double d = s.last_exit - s.state_start;
    s.flow_durations.push_back(d);
    events.push_back({JamEvent::Kind::kJam, k, s.last_exit_step, s.last_exit, d, step});
    s.jammed = true;
    s.state_start = s.last_exit;
  }
  return events;
}

void JamDetector::save(std::vector<double>& f64, std::vector<std::int64_t>& i64) const {
  f64 = {t_quiet_};
  i64 = {static_cast<std::int64_t>(stats_.size())};
  for (const auto& s : stats_) {
    f64.insert(f64.end(), {s.state_start, s.last_exit});
    i64.insert(i64.end(), {s.jammed ? 1 : 0, s.last_exit_step, s.exits,
                           static_cast<std::int64_t>(s.jam_durations.size()),
                           static_cast<std::int64_t>(s.flow_durations.size())});
    f64.insert(f64.end(), s.jam_durations.begin(), s.jam_durations.end());
    f64.insert(f64.end(), s.flow_durations.begin(), s.flow_durations.end());
  }
}

void JamDetector::load(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) {
  std::size_t a = 0, b = 0;
  auto f = [&] {
    if (a >= f64.size()) throw std::runtime_error("jam detector state: too few values");
    return f64[a++];
  };
  auto i = [&] {
    if (b >= i64.size()) throw std::runtime_error("jam detector state: too few counters");
    return i64[b++];
  };
  t_quiet_ = f();
  stats_.assign(static_cast<std::size_t>(i()), {});
  for (auto& s : stats_) {
    s.state_start = f();
    s.last_exit = f();
    s.jammed = i() != 0;
    s.last_exit_step = i();
    s.exits = i();
    const auto nj = i(), nf = i();
    for (std::int64_t q = 0; q < nj; ++q) s.jam_durations.push_back(f());
    for (std::int64_t q = 0; q < nf; ++q) s.flow_durations.push_back(f());
  }
}

}  // namespace silodem
