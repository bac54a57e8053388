#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace silodem {

/// events.jsonl of a run: one JSON object per line, each written with a single write() and
/// flushed to the kernel as it happens, so `tail -f` sees it and a SIGKILL leaves at most a
/// partial last line. Every event carries "seq" (its number K, from 0), "event" (its kind) and
/// "logged_step" (the step at which it was written; a jam's "step" is earlier, backdated).
class EventLog {
 public:
  EventLog() = default;
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  ~EventLog();

  /// Opens path for appending; the next event gets number next_seq.
  void open(const std::string& path, long next_seq);
  bool is_open() const { return fd_ >= 0; }
  /// Writes one event of the given kind; returns its number.
  long write(const std::string& kind, nlohmann::json fields);
  long next_seq() const { return next_seq_; }

 private:
  int fd_ = -1;
  long next_seq_ = 0;
  std::string path_;
};

/// Reads an event log, skipping a final partial line (left by a kill mid-write) and blank
/// lines; throws naming the file and line for any other malformed line.
std::vector<nlohmann::json> read_event_log(const std::string& path);

/// Rewrites an event log keeping only the events logged at a step <= last_step (field
/// "logged_step") (atomically: temp
/// file and rename), for a run resumed from an earlier checkpoint. Returns the next seq.
long truncate_event_log(const std::string& path, long long last_step);

}  // namespace silodem
