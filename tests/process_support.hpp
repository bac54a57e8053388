#pragma once
// Real child processes of the silodem binary (posix_spawn, kill, waitpid) for the end-to-end
// tests: no shell in between, so a signal reaches silodem itself.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace silodem::test {

namespace fs = std::filesystem;

/// Generous: a 2 s run may take minutes on a machine loaded by other builds.
inline constexpr std::chrono::seconds kProcessTimeout{300};

inline std::string read_file_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A running silodem; its stdout and stderr go to files (no pipe to fill up and block it).
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

struct Finished {
  int code = -1;    // exit status, or -1 if it did not exit normally
  int signal = 0;   // the signal that ended it, if any
  bool timed_out = false;
  std::string out, err;
};

/// A folder under the system temp folder, unique to this process and label, removed when done.
class TempFolder {
 public:
  explicit TempFolder(const std::string& label) {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = fs::temp_directory_path() /
            ("silodem_" + label + "_" + std::to_string(::getpid()) + "_" + std::to_string(now));
    fs::create_directories(path_);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Starts `silodem ARGS`; its output goes to log_stem.out / log_stem.err.
inline Child spawn_silodem(const std::vector<std::string>& args, const fs::path& log_stem) {
  Child c;
  c.out = log_stem.string() + ".out";
  c.err = log_stem.string() + ".err";
  std::vector<std::string> all{SILODEM_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int rc = posix_spawn(&c.pid, SILODEM_BINARY, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("posix_spawn " + std::string(SILODEM_BINARY) + " failed");
  return c;
}

/// Waits for the child (polling, so that a hung child fails the test instead of hanging it).
inline Finished wait_for(const Child& c, std::chrono::seconds timeout = kProcessTimeout) {
  Finished f;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) break;
    if (r < 0) throw std::runtime_error("waitpid failed");
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      f.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status)) f.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) f.signal = WTERMSIG(status);
  f.out = read_file_text(c.out);
  f.err = read_file_text(c.err);
  return f;
}

/// Runs `silodem ARGS` to the end.
inline Finished run_silodem(const std::vector<std::string>& args, const fs::path& log_stem) {
  return wait_for(spawn_silodem(args, log_stem));
}

/// The complete lines of an events.jsonl being written that parse (a partial tail is skipped).
inline std::vector<nlohmann::json> complete_events(const fs::path& events) {
  std::vector<nlohmann::json> v;
  std::ifstream in(events);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t a = 0;
  for (std::size_t b; (b = all.find('\n', a)) != std::string::npos; a = b + 1) {
    try {
      v.push_back(nlohmann::json::parse(all.substr(a, b - a)));
    } catch (const nlohmann::json::exception&) {
    }
  }
  return v;
}

/// Polls the run's events.jsonl until a checkpoint event at step >= min_step appears; false if
/// the child ended or the timeout passed first.
inline bool wait_for_checkpoint_event(const Child& c, const fs::path& run_dir, long long min_step,
                                      std::chrono::seconds timeout = kProcessTimeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& e : complete_events(run_dir / "events.jsonl"))
      if (e.value("event", "") == "checkpoint" && e.value("step", -1LL) >= min_step) return true;
    // Peek (WNOWAIT) so that wait_for can still reap it and read its status.
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == c.pid)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

/// The hex of the last "final state hash step=N <hex>" line of a log, and N.
inline std::optional<std::pair<long long, std::string>> final_hash(const std::string& log) {
  const std::string key = "final state hash step=";
  const std::size_t at = log.rfind(key);
  if (at == std::string::npos) return std::nullopt;
  std::istringstream in(log.substr(at + key.size()));
  long long step = -1;
  std::string hex;
  in >> step >> hex;
  if (!in) return std::nullopt;
  return std::make_pair(step, hex);
}

/// Path of the jam scene's config.
inline std::string jam_config() { return std::string(SILODEM_TEST_DATA) + "/jam_small.toml"; }

}  // namespace silodem::test
