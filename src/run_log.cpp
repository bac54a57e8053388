#include "run_log.hpp"

#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

namespace silodem {

RunLog::RunLog(bool live) : live_(live) {}

void RunLog::open(const std::string& path, bool append) {
  file_.open(path, std::ios::out | (append ? std::ios::app : std::ios::trunc));
  if (!file_) throw std::runtime_error(fmt::format("cannot write the log file {}", path));
}

void RunLog::clear_live() {
  if (!live_shown_) return;
  std::fputs("\r\033[K", stdout);
  live_shown_ = false;
}

void RunLog::to_file(std::string_view line) {
  if (!file_.is_open()) return;
  file_ << line << '\n';
  file_.flush();
}

void RunLog::info(std::string_view line) {
  clear_live();
  fmt::print("{}\n", line);
  std::fflush(stdout);
  to_file(line);
}

void RunLog::warn(std::string_view line) {
  clear_live();
  std::fflush(stdout);
  fmt::print(stderr, "warning: {}\n", line);
  to_file(fmt::format("warning: {}", line));
}

void RunLog::error(std::string_view line) {
  clear_live();
  std::fflush(stdout);
  fmt::print(stderr, "error: {}\n", line);
  to_file(fmt::format("error: {}", line));
}

void RunLog::file_only(std::string_view line) { to_file(line); }

void RunLog::live(std::string_view line) {
  if (!live_) return;
  fmt::print("\r\033[K{}", line);
  std::fflush(stdout);
  live_shown_ = true;
}

}  // namespace silodem
