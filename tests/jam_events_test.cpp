// End to end: the jam scene's logged jams and unjams against a brute-force recount of the
// exits from the dumps, and replays of a logged jam (real silodem processes, no mocks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "config.hpp"
#include "event_log.hpp"
#include "lammps_io.hpp"
#include "process_support.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;
using test::Finished;

/// A jam or unjam of the small orifice: logged, or found offline.
struct StateChange {
  std::string kind;  // "jam" or "unjam"
  Step step = 0;
  double time = 0, duration = 0;
};

/// An exit found in the dumps: the first frame that shows the grain's centre below the floor.
struct Recounted {
  ParticleId id = 0;
  Step step = 0;
};

/// One run of the jam scene, shared by the tests of this file (one run per test process).
class JamEvents : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    suite_ = std::make_unique<test::TempFolder>("jam_events");
    run_dir_ = suite_->path() / "run";
    config_ = std::make_unique<Config>(load_config(test::jam_config()));
    run_ = std::make_unique<Finished>(test::run_silodem(
        {"run", test::jam_config(), "--out", run_dir_.string()}, suite_->path() / "run"));
  }
  static void TearDownTestSuite() {
    run_.reset();
    config_.reset();
    suite_.reset();
  }
  void SetUp() override {
    ASSERT_FALSE(run_->timed_out);
    ASSERT_EQ(run_->code, 0) << run_->out << run_->err;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    own_ = std::make_unique<test::TempFolder>(std::string("jam_events_") + info->name());
  }
  void TearDown() override { own_.reset(); }

  /// The logged jams and unjams of the small orifice, in log order.
  static std::vector<StateChange> logged_changes() {
    std::vector<StateChange> v;
    for (const auto& e : read_event_log((run_dir_ / "events.jsonl").string())) {
      const std::string kind = e.value("event", "");
      if ((kind == "jam" || kind == "unjam") && e.value("orifice", "") == "small")
        v.push_back({kind, e.at("step").get<Step>(), e.at("time").get<double>(),
                     e.at("duration").get<double>()});
    }
    return v;
  }

  static inline std::unique_ptr<test::TempFolder> suite_;
  static inline fs::path run_dir_;
  static inline std::unique_ptr<Config> config_;
  static inline std::unique_ptr<Finished> run_;
  std::unique_ptr<test::TempFolder> own_;
};

// One test for (a) and (b): under ctest each test is its own process and repeats the run.
TEST_F(JamEvents, LoggedJamsAndExitsMatchABruteForceRecountOfTheDumps) {
  // (a) The run jams and unjams the small orifice more than once.
  const std::vector<StateChange> changes = logged_changes();
  const auto count = [&](const std::string& kind) {
    return std::count_if(changes.begin(), changes.end(),
                         [&](const StateChange& c) { return c.kind == kind; });
  };
  EXPECT_GE(count("jam"), 2) << "events.jsonl:\n" << test::read_file_text(run_dir_ / "events.jsonl");
  EXPECT_GE(count("unjam"), 2);
  // The state machine alternates: jam, unjam, jam, ... (the run starts flowing).
  for (std::size_t k = 0; k < changes.size(); ++k)
    EXPECT_EQ(changes[k].kind, k % 2 == 0 ? "jam" : "unjam") << "change " << k;
  for (const auto& e : read_event_log((run_dir_ / "events.jsonl").string())) {
    if (e.value("event", "") != "jam") continue;
    EXPECT_TRUE(e.contains("hash") && e.contains("arch") && e.contains("checkpoint")) << e.dump();
    EXPECT_GE(e.at("logged_step").get<Step>(), e.at("step").get<Step>());  // backdated
  }

  // (b) Recount of the exits from the dumps.
  const Config& c = *config_;
  const double floor_y = c.silo.floor_y;
  const Orifice small = c.orifices().at(0);
  const Step frame = c.output.dump_every;
  const double dt = c.contact.dt;
  ASSERT_EQ(frame, 250);
  ASSERT_DOUBLE_EQ(small.left(), 5.7);
  ASSERT_DOUBLE_EQ(small.right(), 8.3);

  const std::vector<DumpFrame> frames = read_lammps_dump((run_dir_ / "dump.lammpstrj").string());
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(c.steps / frame + 1));
  for (std::size_t k = 0; k < frames.size(); ++k) ASSERT_EQ(frames[k].step, Step(k) * frame);
  // A centre already below the line at step 0 would exit at step 1 with no crossing to see.
  for (const auto& [id, a] : frames[0].atoms)
    ASSERT_FALSE(a[1] < floor_y && small.spans(a[0])) << "grain " << id << " starts in the hole";

  // Recount: above (or on) the floor line in one frame, below it inside the small hole in the
  // next. A grain that fell 1.5 d below the line and was put back on top between two frames
  // (never seen below) shows up as a jump upwards from above the line instead.
  std::vector<Recounted> exits;
  std::vector<std::string> unseen;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const DumpFrame& a = frames[k - 1];
    const DumpFrame& b = frames[k];
    ASSERT_EQ(a.atoms.size(), b.atoms.size());  // recirculation keeps every grain
    for (const auto& [id, nb] : b.atoms) {
      const auto it = a.atoms.find(id);
      ASSERT_NE(it, a.atoms.end()) << id;
      const auto& na = it->second;
      if (na[1] >= floor_y && nb[1] < floor_y && small.spans(nb[0])) {
        exits.push_back({id, b.step});
      } else if (na[1] >= floor_y && nb[1] - na[1] > 1.0) {
        // 1 d: a grain moving at a few d/tau rises < 0.2 d in a frame; a reinsertion is >= 2 d up.
        exits.push_back({id, b.step});
        unseen.push_back("grain " + std::to_string(id) + " at step " + std::to_string(b.step));
      }
    }
  }
  // The assumption (falling 1.5 d takes ~1 tau here, a frame is 0.05 tau): every recounted exit
  // shows its grain below the floor in the frame after its crossing, none vanished unseen.
  EXPECT_TRUE(unseen.empty()) << unseen.size() << " exits seen only as reinsertions, first "
                              << unseen.front();
  ASSERT_FALSE(exits.empty());

  // exits.csv's small-orifice rows: the same grains, each at the step of the first frame at or
  // after its logged step (a dump knows an exit only to within one frame interval).
  std::vector<Recounted> csv;
  {
    std::ifstream in(run_dir_ / "exits.csv");
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, "step,time,orifice,id,x");
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream s(line);
      for (std::string cell; std::getline(s, cell, ',');) f.push_back(cell);
      ASSERT_EQ(f.size(), 5u) << line;
      if (f[2] == "small") csv.push_back({std::stoll(f[3]), std::stoll(f[0])});
    }
  }
  EXPECT_EQ(exits.size(), csv.size());
  std::vector<bool> used(csv.size(), false);
  for (const Recounted& r : exits) {
    bool found = false;
    for (std::size_t q = 0; q < csv.size() && !found; ++q)
      if (!used[q] && csv[q].id == r.id && csv[q].step <= r.step && r.step < csv[q].step + frame)
        used[q] = found = true;
    EXPECT_TRUE(found) << "recounted exit of grain " << r.id << " at frame step " << r.step
                       << " is not in exits.csv";
  }

  // The detector offline on the recounted exits: flowing -> jammed after no exit for t_quiet
  // (backdated to the last exit), jammed -> flowing at the next exit. Like the online one, a
  // jam needs a gap strictly longer than t_quiet (an exit at last + t_quiet is seen first),
  // and at the end of the run a quiet spell of t_quiet is enough.
  const Step quiet = std::llround(c.jam.t_quiet / dt);
  std::vector<StateChange> offline;
  bool jammed = false;
  Step last = 0, state_start = 0;
  const auto jam = [&] {
    offline.push_back({"jam", last, double(last) * dt, double(last - state_start) * dt});
    jammed = true;
    state_start = last;
  };
  std::vector<Step> gaps;
  for (const Recounted& r : exits) {
    gaps.push_back(r.step - last);
    if (!jammed && r.step - last > quiet) jam();
    if (jammed) {
      offline.push_back({"unjam", r.step, double(r.step) * dt, double(r.step - state_start) * dt});
      jammed = false;
      state_start = r.step;
    }
    last = r.step;
  }
  gaps.push_back(c.steps - last);
  if (!jammed && c.steps - last >= quiet) jam();
  // Frame rounding moves each gap by less than a frame; a gap that close to t_quiet could
  // flip a jam decision, and then the comparison below would not be a test of the detector.
  for (Step g : gaps) ASSERT_GT(std::abs(g - quiet), frame) << "gap of " << g << " steps";

  const std::vector<StateChange> logged = logged_changes();
  ASSERT_EQ(offline.size(), logged.size());
  for (std::size_t k = 0; k < logged.size(); ++k) {
    const StateChange& o = offline[k];
    const StateChange& l = logged[k];
    EXPECT_EQ(o.kind, l.kind) << "change " << k;
    // A jam's time is its last exit's and an unjam's is its exit's; the recount puts an exit
    // at the first frame after it, so 0 <= recount - logged < one dump interval (0.05 tau).
    const double tolerance = double(frame) * dt;
    EXPECT_NEAR(o.time, l.time, tolerance) << o.kind << " " << k;
    EXPECT_GE(o.time, l.time - 1e-9) << o.kind << " " << k;  // 1e-9: rounding of step * dt
    // A duration is a difference of two such times, each late by [0, 0.05): off by < 0.05.
    EXPECT_NEAR(o.duration, l.duration, tolerance) << o.kind << " " << k;
  }
  std::printf("recounted %zu small-orifice exits (exits.csv %zu), %zu jams and unjams\n",
              exits.size(), csv.size(), offline.size());
}

/// seq of the first logged jam of the small orifice that is backdated to an exit (not to the
/// start of the run).
long first_real_jam(const fs::path& run_dir) {
  for (const auto& e : read_event_log((run_dir / "events.jsonl").string()))
    if (e.value("event", "") == "jam" && e.value("orifice", "") == "small" &&
        e.at("step").get<Step>() > 0)
      return e.at("seq").get<long>();
  return -1;
}

TEST_F(JamEvents, ReplayOfALoggedJamMatchesAtOneAndTwoThreadsAndCatchesATamperedHash) {
  const long seq = first_real_jam(run_dir_);
  ASSERT_GE(seq, 0);
  for (const int threads : {1, 2}) {
    const fs::path out = own_->path() / ("replay-t" + std::to_string(threads));
    const Finished r = test::run_silodem(
        {"replay", run_dir_.string(), "--event", std::to_string(seq), "--threads",
         std::to_string(threads), "--out", out.string()},
        own_->path() / ("replay-t" + std::to_string(threads)));
    ASSERT_FALSE(r.timed_out);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("matches the logged hash"), std::string::npos) << r.out << r.err;
    EXPECT_NE(r.out.find("threads " + std::to_string(threads)), std::string::npos) << r.out;
    EXPECT_FALSE(read_lammps_dump((out / "dump.lammpstrj").string()).empty());
  }

  // A tampered logged hash (in a copy of the run) fails loudly.
  const fs::path copy = own_->path() / "tampered";
  fs::copy(run_dir_, copy, fs::copy_options::recursive);
  // Change one hex digit of the jam's logged hash in the copy only.
  std::string text;
  for (const auto& e : read_event_log((copy / "events.jsonl").string())) {
    nlohmann::json line = e;
    if (line.at("seq").get<long>() == seq) {
      std::string h = line.at("hash").get<std::string>();
      h.back() = h.back() == '0' ? '1' : '0';
      line["hash"] = h;
    }
    text += line.dump() + "\n";
  }
  std::ofstream(copy / "events.jsonl", std::ios::trunc) << text;

  const Finished r = test::run_silodem(
      {"replay", copy.string(), "--event", std::to_string(seq), "--out", (copy / "replay").string()},
      own_->path() / "replay");
  ASSERT_FALSE(r.timed_out);
  EXPECT_EQ(r.code, 4) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("MISMATCH"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(r.out.find("matches the logged hash"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace silodem
