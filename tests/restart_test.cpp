// End to end: a jam-scene run stopped by SIGTERM or SIGKILL part-way and resumed (also from
// corrupted checkpoints) ends bit for bit like an uninterrupted one (real processes, signals).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "checkpoint.hpp"
#include "event_log.hpp"
#include "process_support.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;
using test::Finished;

/// The step after which a run is stopped: the checkpoint of step 20000 (a third of the run).
constexpr long long kStopAfter = 20000;

/// The jam and unjam events of a run: what must not depend on how the run was cut.
std::vector<std::string> state_changes(const fs::path& run_dir) {
  std::vector<std::string> v;
  for (const auto& e : read_event_log((run_dir / "events.jsonl").string())) {
    const std::string kind = e.value("event", "");
    if (kind != "jam" && kind != "unjam") continue;
    nlohmann::json key = {{"event", kind}, {"step", e["step"]}, {"time", e["time"]},
                          {"orifice", e["orifice"]}, {"duration", e["duration"]},
                          {"hash", e["hash"]}, {"logged_step", e["logged_step"]}};
    if (e.contains("arch")) key["arch"] = e["arch"];
    v.push_back(key.dump());
  }
  return v;
}

/// Every line of an event log parses (all of them if whole, else all but a partial last one).
void expect_json_lines(const fs::path& events, bool allow_partial_tail) {
  const std::string text = test::read_file_text(events);
  ASSERT_FALSE(text.empty());
  std::vector<std::string> lines;
  std::size_t a = 0;
  for (std::size_t b; (b = text.find('\n', a)) != std::string::npos; a = b + 1)
    lines.push_back(text.substr(a, b - a));
  const bool partial_tail = a < text.size();  // text after the last newline
  EXPECT_TRUE(allow_partial_tail || !partial_tail) << "partial last line: " << text.substr(a);
  long seq = 0;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    nlohmann::json e;
    ASSERT_NO_THROW(e = nlohmann::json::parse(lines[k])) << events << ":" << k + 1 << ": " << lines[k];
    EXPECT_EQ(e.value("seq", -1L), seq++) << lines[k];  // numbered from 0, no gap
  }
  if (partial_tail) {
    // A tail that happens to be a whole object lacks only its newline: still fine.
    std::printf("partial last line of %zu bytes after %zu whole lines\n", text.size() - a,
                lines.size());
  }
  // The product's reader agrees and keeps every whole line.
  std::vector<nlohmann::json> read;
  ASSERT_NO_THROW(read = read_event_log(events.string()));
  EXPECT_GE(read.size(), lines.size());
  EXPECT_LE(read.size(), lines.size() + 1);
}

class Restart : public ::testing::Test {
 protected:
  /// (a) The uninterrupted run, once per test process (under ctest, once per test).
  static void SetUpTestSuite() {
    suite_ = std::make_unique<test::TempFolder>("restart");
    baseline_ = suite_->path() / "baseline";
    const Finished r =
        test::run_silodem({"run", test::jam_config(), "--out", baseline_.string()}, baseline_);
    baseline_ok_ = !r.timed_out && r.code == 0;
    baseline_output_ = r.out + r.err;
    const auto h = test::final_hash(test::read_file_text(baseline_ / "log.txt"));
    if (h) hash_ = *h;
  }
  static void TearDownTestSuite() { suite_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(baseline_ok_) << baseline_output_;
    ASSERT_EQ(hash_.first, 60000) << "no final hash of step 60000 in the baseline's log";
    ASSERT_EQ(hash_.second.size(), 16u);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    own_ = std::make_unique<test::TempFolder>(std::string("restart_") + info->name());
  }
  void TearDown() override { own_.reset(); }

  /// Starts the jam scene in dir, waits until its checkpoint of kStopAfter (or a later one) is
  /// logged, then sends sig and waits for the process to end.
  Finished interrupted_run(const fs::path& dir, int sig) {
    const test::Child c = test::spawn_silodem({"run", test::jam_config(), "--out", dir.string()}, dir);
    const bool reached = test::wait_for_checkpoint_event(c, dir, kStopAfter);
    if (reached) ::kill(c.pid, sig);
    Finished f = test::wait_for(c);
    EXPECT_TRUE(reached) << "the run ended or hung before its checkpoint of step " << kStopAfter
                         << ":\n" << f.out << f.err;
    return f;
  }

  Finished resume(const fs::path& dir, const std::string& log_name = "resume") {
    return test::run_silodem({"resume", dir.string()}, dir.parent_path() / (dir.filename().string() + "." + log_name));
  }

  /// The resumed run ends like the uninterrupted one: final hash and the exit and dump records.
  void expect_same_as_baseline(const fs::path& dir) {
    const auto h = test::final_hash(test::read_file_text(dir / "log.txt"));
    ASSERT_TRUE(h.has_value()) << test::read_file_text(dir / "log.txt");
    EXPECT_EQ(*h, hash_);
    EXPECT_TRUE(test::read_file_text(dir / "exits.csv") == test::read_file_text(baseline_ / "exits.csv"))
        << "exits.csv differs from the uninterrupted run's";
    EXPECT_TRUE(test::read_file_text(dir / "dump.lammpstrj") ==
                test::read_file_text(baseline_ / "dump.lammpstrj"))
        << "dump.lammpstrj differs from the uninterrupted run's";
    EXPECT_EQ(state_changes(dir), state_changes(baseline_));
    const auto summary = nlohmann::json::parse(test::read_file_text(dir / "summary.json"));
    EXPECT_EQ(summary.value("state_hash", ""), hash_.second);
    // The log's exit tally counts the exits before the checkpoint too.
    EXPECT_EQ(last_exits_line(dir), last_exits_line(baseline_));
  }

  /// The last "exits: small N, large M" line of a run directory's log.
  static std::string last_exits_line(const fs::path& dir) {
    std::istringstream log(test::read_file_text(dir / "log.txt"));
    std::string line, last;
    while (std::getline(log, line))
      if (line.rfind("exits: ", 0) == 0) last = line;
    return last;
  }

  static inline std::unique_ptr<test::TempFolder> suite_;
  static inline fs::path baseline_;
  static inline bool baseline_ok_ = false;
  static inline std::string baseline_output_;
  static inline std::pair<long long, std::string> hash_{-1, ""};
  std::unique_ptr<test::TempFolder> own_;
};

TEST_F(Restart, SigtermStopsWithACheckpointAndResumeEndsLikeTheUninterruptedRun) {
  // (a) The uninterrupted run's own records agree on its final hash H.
  const auto summary = nlohmann::json::parse(test::read_file_text(baseline_ / "summary.json"));
  EXPECT_EQ(summary.value("state_hash", ""), hash_.second);
  const auto events = read_event_log((baseline_ / "events.jsonl").string());
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().value("event", ""), "run_end");
  EXPECT_EQ(events.back().value("hash", ""), hash_.second);

  // (b) SIGTERM part-way: exit 130 after writing a checkpoint and the summary.
  const fs::path dir = own_->path() / "run";
  const Finished stopped = interrupted_run(dir, SIGTERM);
  ASSERT_FALSE(stopped.timed_out);
  ASSERT_EQ(stopped.code, 130) << stopped.out << stopped.err;
  const auto stop = test::final_hash(test::read_file_text(dir / "log.txt"));
  ASSERT_TRUE(stop.has_value());
  EXPECT_GE(stop->first, kStopAfter);
  EXPECT_LT(stop->first, 60000);
  EXPECT_TRUE(fs::exists(checkpoint_path((dir / "checkpoints").string(), stop->first)));
  EXPECT_TRUE(nlohmann::json::parse(test::read_file_text(dir / "summary.json")).value("interrupted", false));
  expect_json_lines(dir / "events.jsonl", false);

  const Finished r = resume(dir);
  ASSERT_FALSE(r.timed_out);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expect_same_as_baseline(dir);
  expect_json_lines(dir / "events.jsonl", false);
}

TEST_F(Restart, SigkillLeavesReadableRecordsAndResumeEndsLikeTheUninterruptedRun) {
  const fs::path dir = own_->path() / "run";
  const Finished killed = interrupted_run(dir, SIGKILL);
  ASSERT_FALSE(killed.timed_out);
  ASSERT_EQ(killed.signal, SIGKILL) << killed.out << killed.err;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));  // no chance to write it

  // (d) At most a partial last line (a kill mid-write), every other line whole.
  expect_json_lines(dir / "events.jsonl", true);

  // (c) Resume from the last rolling checkpoint.
  const auto newest = newest_valid_checkpoint((dir / "checkpoints").string());
  ASSERT_TRUE(newest.has_value());
  EXPECT_GE(newest->second.step, kStopAfter);
  const Finished r = resume(dir);
  ASSERT_FALSE(r.timed_out);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("(step " + std::to_string(newest->second.step) + ")"), std::string::npos)
      << r.out;
  expect_same_as_baseline(dir);
  expect_json_lines(dir / "events.jsonl", false);  // rewritten on resume: no partial line left
}

TEST_F(Restart, CorruptedNewestCheckpointIsRefusedByNameAndResumeUsesThePreviousOne) {
  const fs::path stopped = own_->path() / "stopped";
  const Finished s = interrupted_run(stopped, SIGTERM);
  ASSERT_FALSE(s.timed_out);
  ASSERT_EQ(s.code, 130) << s.out << s.err;
  const std::vector<std::string> all = list_checkpoints((stopped / "checkpoints").string());
  ASSERT_GE(all.size(), 2u);
  const std::string newest = fs::path(all.back()).filename().string();
  const std::string previous = fs::path(all[all.size() - 2]).filename().string();

  struct Damage {
    std::string name;
    std::function<void(const fs::path&)> apply;
  };
  const std::vector<Damage> damages = {
      {"truncated",
       [](const fs::path& p) { fs::resize_file(p, fs::file_size(p) / 2); }},
      {"flipped",
       [](const fs::path& p) {
         // Eight bytes in the middle of the file (the particle arrays' raw data).
         std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
         const auto mid = static_cast<std::streamoff>(fs::file_size(p) / 2);
         for (std::streamoff k = 0; k < 8; ++k) {
           f.seekg(mid + k);
           const char c = static_cast<char>(f.get());
           f.seekp(mid + k);
           f.put(static_cast<char>(c ^ 0x5a));
         }
       }},
  };
  for (const Damage& d : damages) {
    SCOPED_TRACE(d.name);
    const fs::path dir = own_->path() / d.name;
    fs::copy(stopped, dir, fs::copy_options::recursive);
    d.apply(dir / "checkpoints" / newest);
    const Finished r = resume(dir);
    ASSERT_FALSE(r.timed_out);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const std::string refused = "refused checkpoint: ";
    EXPECT_NE(r.err.find(refused), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(newest), std::string::npos) << r.err;
    const std::string log = test::read_file_text(dir / "log.txt");
    EXPECT_NE(log.find(refused), std::string::npos) << log;
    EXPECT_NE(log.find((dir / "checkpoints" / newest).string()), std::string::npos) << log;
    // It resumed from the previous checkpoint (the resume event names the file it used).
    std::string used;
    for (const auto& e : read_event_log((dir / "events.jsonl").string()))
      if (e.value("event", "") == "resume") used = e.value("checkpoint", "");
    EXPECT_EQ(used, previous);
    expect_same_as_baseline(dir);
  }
}

}  // namespace
}  // namespace silodem
