#include <gtest/gtest.h>

#include "jam_detector.hpp"

namespace silodem {
namespace {

std::vector<ExitEvent> exit_at(int orifice) { return {{1, orifice, 0.0}}; }

// Exits of orifice 0 at t = 0.1 .. 1.0, a gap, exits again from t = 5.0: with t_quiet = 1 the
// jam is detected at t = 2.0 and backdated to the last exit at 1.0; the unjam comes at 5.0.
TEST(JamDetector, BackdatesJamAndEndsItAtTheNextExit) {
  const double dt = 0.1;
  JamDetector det(1.0, 1, 0, 0.0);
  std::vector<JamEvent> all;
  for (Step s = 1; s <= 80; ++s) {
    const double t = s * dt;
    const bool exits = (s <= 10) || (s >= 50 && s <= 55);
    auto ev = det.update(s, t, exits ? exit_at(0) : std::vector<ExitEvent>{});
    all.insert(all.end(), ev.begin(), ev.end());
  }
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].kind, JamEvent::Kind::kJam);
  EXPECT_EQ(all[0].step, 10);
  EXPECT_EQ(all[0].detected_step, 20);
  EXPECT_DOUBLE_EQ(all[0].duration, 1.0);  // the flow from t = 0 to the last exit
  EXPECT_EQ(all[1].kind, JamEvent::Kind::kUnjam);
  EXPECT_EQ(all[1].step, 50);
  EXPECT_NEAR(all[1].duration, 4.0, 1e-12);  // jammed from 1.0 to 5.0
  EXPECT_EQ(all[2].kind, JamEvent::Kind::kJam);
  EXPECT_EQ(all[2].step, 55);
  const auto& st = det.stats()[0];
  EXPECT_EQ(st.exits, 16);
  ASSERT_EQ(st.jam_durations.size(), 1u);
  ASSERT_EQ(st.flow_durations.size(), 2u);
  EXPECT_NEAR(st.flow_durations[1], 0.5, 1e-12);
  EXPECT_TRUE(st.jammed);
}

TEST(JamDetector, ShortGapsAreNotJams) {
  JamDetector det(1.0, 2, 0, 0.0);
  for (Step s = 1; s <= 100; ++s) {
    // Orifice 1 exits every 0.9 tau (< t_quiet): always flowing.
    const bool exits = s % 9 == 0;
    auto ev = det.update(s, s * 0.1, exits ? exit_at(1) : std::vector<ExitEvent>{});
    for (const auto& e : ev) EXPECT_EQ(e.orifice, 0) << "orifice 1 never pauses for t_quiet";
  }
  EXPECT_FALSE(det.stats()[1].jammed);
  EXPECT_TRUE(det.stats()[0].jammed);  // never flowed: jammed from the start
}

TEST(JamDetector, SaveLoadRoundTrip) {
  JamDetector a(0.7, 2, 0, 0.0);
  for (Step s = 1; s <= 60; ++s) a.update(s, s * 0.1, s % 13 == 0 ? exit_at(s % 2) : std::vector<ExitEvent>{});
  std::vector<double> f;
  std::vector<std::int64_t> i;
  a.save(f, i);
  JamDetector b(1.0, 1, 0, 0.0);
  b.load(f, i);
  std::vector<double> f2;
  std::vector<std::int64_t> i2;
  b.save(f2, i2);
  EXPECT_EQ(f, f2);
  EXPECT_EQ(i, i2);
  // Both continue identically.
  for (Step s = 61; s <= 120; ++s) {
    const auto ex = s % 7 == 0 ? exit_at(0) : std::vector<ExitEvent>{};
    EXPECT_EQ(a.update(s, s * 0.1, ex).size(), b.update(s, s * 0.1, ex).size());
  }
}

}  // namespace
}  // namespace silodem
