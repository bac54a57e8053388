#include "run_directory.hpp"

#include <cctype>
#include <chrono>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace silodem {

namespace fs = std::filesystem;

std::string utc_timestamp() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

namespace {

/// run.name with every character that is awkward in a path replaced by '_'.
std::string safe_name(const std::string& name) {
  std::string s = name;
  for (char& ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
      ch = '_';
  return s.empty() || s[0] == '.' ? "run" + s : s;
}

}  // namespace

RunDirectory RunDirectory::open(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (!fs::is_directory(p, ec))
    throw std::runtime_error(fmt::format("{}: not a directory (expected a run directory)", path));
  if (!fs::exists(p / kConfigFile, ec))
    throw std::runtime_error(
        fmt::format("{}: not a run directory (no {} in it)", path, kConfigFile));
  return RunDirectory(p);
}

RunDirectory RunDirectory::create(const Config& c, const std::string& out) {
  std::error_code ec;
  if (!out.empty()) {
    const fs::path p(out);
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec))
        throw std::runtime_error(fmt::format("--out {}: exists and is not a directory", out));
      if (!fs::is_empty(p, ec))
        throw std::runtime_error(fmt::format(
            "--out {}: directory exists and is not empty (a run directory is never reused)", out));
      return RunDirectory(p);
    }
    fs::create_directories(p, ec);
    if (ec) throw std::runtime_error(fmt::format("--out {}: cannot create: {}", out, ec.message()));
    return RunDirectory(p);
  }
  const fs::path base = fs::path("runs");
  fs::create_directories(base, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", base.string(), ec.message()));
  const std::string stem = safe_name(c.name) + "-" + utc_timestamp();
  for (int k = 1; k < 1000; ++k) {
    const fs::path p = base / (k == 1 ? stem : fmt::format("{}-{}", stem, k));
    if (fs::create_directory(p, ec)) return RunDirectory(p);
    if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", p.string(), ec.message()));
  }
  throw std::runtime_error(fmt::format("cannot find a free run directory name for {}", stem));
}

void RunDirectory::write_config(const Config& c) const {
  const fs::path p = file(kConfigFile);
  std::ofstream f(p);
  f << to_toml(c);
  if (!f) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

}  // namespace silodem
