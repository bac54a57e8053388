#pragma once
#include <filesystem>
#include <string>

#include "config.hpp"

namespace silodem {

/// The folder of one run: config.resolved.toml, log.txt and dump.lammpstrj.
class RunDirectory {
 public:
  /// Creates `out` (which must not exist or be empty), or runs/<run.name>-<UTC timestamp>
  /// when `out` is empty. Throws std::runtime_error naming the folder.
  static RunDirectory create(const Config& c, const std::string& out);

  /// An existing run directory (for resume and replay); throws naming the folder if it is
  /// not one (no config.resolved.toml).
  static RunDirectory open(const std::string& path);

  const std::filesystem::path& path() const { return path_; }
  /// A file inside the run directory.
  std::filesystem::path file(const std::string& name) const { return path_ / name; }
  /// Writes config.resolved.toml (to_toml).
  void write_config(const Config& c) const;

  static constexpr const char* kConfigFile = "config.resolved.toml";
  static constexpr const char* kLogFile = "log.txt";
  static constexpr const char* kDumpFile = "dump.lammpstrj";
  static constexpr const char* kEventsFile = "events.jsonl";
  static constexpr const char* kExitsFile = "exits.csv";
  static constexpr const char* kProbeFile = "probe.csv";
  static constexpr const char* kSummaryFile = "summary.json";
  static constexpr const char* kCheckpointDir = "checkpoints";

 private:
  explicit RunDirectory(std::filesystem::path p) : path_(std::move(p)) {}
  std::filesystem::path path_;
};

/// The current UTC time as 20240131T235959Z.
std::string utc_timestamp();

}  // namespace silodem
