#pragma once
#include <fstream>
#include <string>
#include <string_view>

namespace silodem {

/// The terminal and log.txt of a run: log.txt holds what the terminal shows (except the live
/// progress line), every warning, and log-only lines such as state hashes.
class RunLog {
 public:
  /// Terminal only until open(); `live` enables the \r progress line (stdout is a terminal).
  explicit RunLog(bool live);
  /// Starts mirroring into the file at path (truncated, or appended to for a resumed run).
  void open(const std::string& path, bool append = false);
  bool is_open() const { return file_.is_open(); }
  bool live_enabled() const { return live_; }

  /// A line on stdout and in the file.
  void info(std::string_view line);
  /// "warning: ..." on stderr and in the file.
  void warn(std::string_view line);
  /// "error: ..." on stderr and in the file.
  void error(std::string_view line);
  /// A line in the file only.
  void file_only(std::string_view line);
  /// Replaces the live progress line on the terminal (ignored without a terminal).
  void live(std::string_view line);

 private:
  void clear_live();
  void to_file(std::string_view line);

  bool live_;
  bool live_shown_ = false;
  std::ofstream file_;
};

}  // namespace silodem
