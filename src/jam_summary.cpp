#include "jam_summary.hpp"

#include <fstream>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "event_log.hpp"

namespace silodem {

namespace {

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Jammed intervals [start, end) of an orifice from the event log (an open one ends at t_now).
std::vector<std::pair<double, double>> jam_intervals(const std::string& events,
                                                     const std::string& orifice, double t_now) {
  std::vector<std::pair<double, double>> out;
  double start = -1;
  for (const auto& e : read_event_log(events)) {
    if (!e.contains("orifice") || e["orifice"] != orifice) continue;
    if (e["event"] == "jam") start = e["time"].get<double>();
    if (e["event"] == "unjam" && start >= 0) {
      out.emplace_back(start, e["time"].get<double>());
      start = -1;
    }
  }
  if (start >= 0) out.emplace_back(start, t_now);
  return out;
}

/// Mean u of the probe samples inside the intervals (and the number of such samples).
std::pair<double, long> mean_u_inside(const std::string& probe,
                                      const std::vector<std::pair<double, double>>& jams) {
  std::ifstream in(probe);
  std::string line;
  std::getline(in, line);  // header
  double sum = 0;
  long n = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string step, time, grains, v, u;
    if (!std::getline(s, step, ',') || !std::getline(s, time, ',') ||
        !std::getline(s, grains, ',') || !std::getline(s, v, ',') || !std::getline(s, u, ','))
      continue;
    const double t = std::stod(time);
    if (std::stol(grains) == 0) continue;
    for (const auto& [a, b] : jams)
      if (t >= a && t < b) {
        sum += std::stod(u);
        ++n;
        break;
      }
  }
  return {n ? sum / static_cast<double>(n) : 0.0, n};
}

}  // namespace

nlohmann::json jam_summary(const EventRecorder& rec, double t_start, double t_now, Step step,
                           const std::string& events_path, const std::string& probe_path,
                           bool interrupted) {
  nlohmann::json s;
  s["step"] = step;
  s["time"] = t_now;
  s["interrupted"] = interrupted;
  s["t_quiet"] = rec.detector().t_quiet();
  const double elapsed = t_now - t_start;
  nlohmann::json exits = nlohmann::json::object();
  for (std::size_t k = 0; k < rec.names().size(); ++k)
    exits[rec.names()[k]] = {{"exits", rec.exit_counts()[k]},
                             {"flow_rate", elapsed > 0 ? rec.exit_counts()[k] / elapsed : 0.0}};
  s["exits"] = exits;
  nlohmann::json jam = nlohmann::json::object();
  for (std::size_t k = 0; k < rec.tracked().size(); ++k) {
    const auto& st = rec.detector().stats()[k];
    const std::string& name = rec.names()[rec.tracked()[k]];
    nlohmann::json o;
    o["n_u"] = st.jam_durations.size();
    o["jams"] = st.flow_durations.size();
    o["mean_t_j"] = mean(st.jam_durations);
    o["mean_t_f"] = mean(st.flow_durations);
    o["completed_jams"] = st.jam_durations.size();
    o["completed_flows"] = st.flow_durations.size();
    o["last_state"] = st.jammed ? "jammed" : "flowing";
    o["last_state_censored_duration"] = t_now - st.state_start;
    if (k == 0) {
      const auto [u, n] = mean_u_inside(probe_path, jam_intervals(events_path, name, t_now));
      o["mean_u_jammed"] = u;
      o["probe_samples_jammed"] = n;
    }
    jam[name] = o;
  }
  s["jamming"] = jam;
  return s;
}

std::vector<std::string> summary_lines(const nlohmann::json& s) {
  std::vector<std::string> out;
  for (const auto& [name, o] : s["jamming"].items())
    out.push_back(fmt::format(
        "{} orifice: n_u {}  <t_j> {:.4g} tau ({} jams ended)  <t_f> {:.4g} tau ({} flows ended)  "
        "last state {} for {:.4g} tau (censored)",
        name, o["n_u"].get<long>(), o["mean_t_j"].get<double>(), o["completed_jams"].get<long>(),
        o["mean_t_f"].get<double>(), o["completed_flows"].get<long>(),
        o["last_state"].get<std::string>(), o["last_state_censored_duration"].get<double>()));
  for (const auto& [name, o] : s["exits"].items())
    out.push_back(fmt::format("{} orifice: {} exits, flow rate {:.4g} grains/tau", name,
                              o["exits"].get<long>(), o["flow_rate"].get<double>()));
  return out;
}

}  // namespace silodem
