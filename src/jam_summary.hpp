#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "event_recorder.hpp"

namespace silodem {

/// The run's jamming statistics: per tracked orifice n_u (unjams), <t_j>, <t_f>, their counts,
/// the state still open at the end (censored, not in the means); exits and flow rate of every
/// orifice; <u> over the probe samples taken while the small orifice was jammed (read back
/// from probe.csv and events.jsonl, so a resumed run counts its whole history).
nlohmann::json jam_summary(const EventRecorder& rec, double t_start, double t_now, Step step,
                           const std::string& events_path, const std::string& probe_path,
                           bool interrupted);

/// The summary as a few log lines.
std::vector<std::string> summary_lines(const nlohmann::json& s);

}  // namespace silodem
