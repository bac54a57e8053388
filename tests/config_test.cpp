#include "config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

namespace silodem {
namespace {

namespace fs = std::filesystem;

/// A fresh temporary folder per test, removed afterwards.
class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("silodem_config_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Writes a file into the temporary folder and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  /// The message of the ConfigError that loading `text` (with overrides) must throw.
  std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
    const std::string path = write("bad.toml", text);
    try {
      load_config(path, sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no ConfigError for:\n" << text;
    return "";
  }

  fs::path dir_;
};

/// Checks that a message contains every piece.
void expect_has(const std::string& msg, std::initializer_list<std::string> pieces) {
  for (const auto& p : pieces)
    EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in:\n" << msg;
}

TEST_F(ConfigTest, DefaultsArePaperValues) {
  const Config c;
  EXPECT_EQ(c.contact.kn, 2e6);
  EXPECT_EQ(c.contact.kt, 2.0 / 7.0 * 2e6);
  EXPECT_EQ(c.contact.gamma_n, 50.0);
  EXPECT_EQ(c.contact.gamma_t, 25.0);
  EXPECT_EQ(c.contact.dt, 2.5e-5);
  EXPECT_EQ(c.silo.large_width, 8.0);
  EXPECT_EQ(c.silo.small_width, 4.0);
  EXPECT_EQ(c.grains.polydispersity, 0.15);
  EXPECT_EQ(c.floor.model, FloorModel::kParticles);
  EXPECT_EQ(c.initial.source, InitialSource::kSedimentation);
}

TEST_F(ConfigTest, EmptyFileGivesDefaultsWithoutWarnings) {
  const std::string path = write("empty.toml", "");
  const Config c = load_config(path);
  EXPECT_EQ(c.source_path, path);
  EXPECT_EQ(c.contact.kn, 2e6);
  EXPECT_EQ(c.contact.kt, 2.0 / 7.0 * 2e6);
  EXPECT_EQ(c.contact.dt, 2.5e-5);
  EXPECT_EQ(c.silo.large_width, 8.0);
  EXPECT_EQ(c.silo.small_width, 4.0);
  EXPECT_EQ(c.grains.polydispersity, 0.15);
  EXPECT_TRUE(c.warnings.empty());
  Config code;
  EXPECT_NO_THROW(validate_config(code));
  EXPECT_TRUE(code.warnings.empty());
}

TEST_F(ConfigTest, SceneAndOrificesFollowTheConfig) {
  const Config c = load_config(write("a.toml", R"(
[silo]
width = 150
floor_y = 4
walls = false
g = 2
[orifices]
small_centre = 30
distance = 80
[floor]
model = "analytic"
particle_diameter = 0.2
)"));
  const auto h = c.orifices();
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].centre, 30.0);
  EXPECT_EQ(h[0].width, 4.0);
  EXPECT_EQ(h[1].centre, 110.0);
  EXPECT_EQ(h[1].width, 8.0);
  const SceneGeometry s = c.scene();
  EXPECT_EQ(s.width, 150.0);
  EXPECT_FALSE(s.walls);
  EXPECT_TRUE(s.gravity);
  EXPECT_EQ(s.g, 2.0);
  EXPECT_TRUE(s.floor);
  EXPECT_EQ(s.floor_model, FloorModel::kAnalytic);
  EXPECT_EQ(s.floor_y, 4.0);
  EXPECT_EQ(s.floor_particle_diameter, 0.2);
  ASSERT_EQ(s.orifices.size(), 2u);
  EXPECT_EQ(s.orifice_at(30.0), 0);
  EXPECT_EQ(s.orifice_at(110.0), 1);
}

TEST_F(ConfigTest, ClosedLargeOrificeIsLeftOut) {
  // With the large orifice closed its geometry does not matter.
  const Config c = load_config(write("a.toml", "[orifices]\nlarge = false\ndistance = 1\n"));
  ASSERT_EQ(c.orifices().size(), 1u);
  EXPECT_EQ(c.scene().orifices.size(), 1u);
}

TEST_F(ConfigTest, IntegersAreAcceptedForFloats) {
  const Config c = load_config(write("a.toml", "[contact]\nkn = 3000000\nmu = 0\n"));
  EXPECT_EQ(c.contact.kn, 3e6);
  EXPECT_EQ(c.contact.mu, 0.0);
}

TEST_F(ConfigTest, IntegralFloatsAreAcceptedForIntegers) {
  const Config c = load_config(write("a.toml", "[run]\nsteps = 5e8\n"));
  EXPECT_EQ(c.steps, 500000000);
  expect_has(error_of("[run]\nsteps = 1.5\n"), {"run.steps = 1.5", "expected an integer"});
}

TEST_F(ConfigTest, UnknownKeySuggestsTheKnownOne) {
  const std::string msg = error_of("[contact]\nmu = 0.1\nfriction = 0.2\n");
  expect_has(msg, {"unknown key 'contact.friction'", "did you mean 'contact.mu'?",
                   "bad.toml:3:", "known keys of [contact]: kn, kt, gamma_n, gamma_t, mu, dt"});
  expect_has(error_of("[contact]\ngama_n = 3\n"),
             {"unknown key 'contact.gama_n'", "did you mean 'contact.gamma_n'?"});
  // A key in the wrong table points to the right one.
  expect_has(error_of("[silo]\nsmall_width = 3\n"),
             {"unknown key 'silo.small_width'", "did you mean 'orifices.small_width'?"});
  // A key outside any table.
  expect_has(error_of("steps = 3\n"), {"unknown key 'steps'", "did you mean 'run.steps'?"});
}

TEST_F(ConfigTest, UnknownTableSuggestsTheKnownOne) {
  const std::string msg = error_of("[run]\nsteps = 3\n[neighbour]\nskin = 0.3\n");
  expect_has(msg, {"bad.toml:3:1", "unknown table [neighbour]", "did you mean [neighbor]?",
                   "known tables: [run], [silo]"});
  expect_has(error_of("[contacts]\nmu = 1\n"), {"did you mean [contact]?"});
}

TEST_F(ConfigTest, EveryUnknownKeyIsReportedInFileOrder) {
  const std::string msg = error_of("[contact]\nfoo = 1\n[silo]\nbar = 2\n");
  const auto foo = msg.find("contact.foo"), bar = msg.find("silo.bar");
  ASSERT_NE(foo, std::string::npos);
  ASSERT_NE(bar, std::string::npos);
  EXPECT_LT(foo, bar);
  expect_has(msg, {"bad.toml:2:", "bad.toml:4:"});
}

TEST_F(ConfigTest, WrongTypesNameKeyValuePlaceAndType) {
  expect_has(error_of("[contact]\nmu = \"high\"\n"),
             {"bad.toml:2:6", "contact.mu = \"high\"", "expected a number", "got a string"});
  expect_has(error_of("[silo]\nwalls = 1\n"),
             {"bad.toml:2:9", "silo.walls = 1", "expected a boolean"});
  expect_has(error_of("[run]\nname = 3\n"), {"run.name = 3", "expected a string"});
  expect_has(error_of("[output]\ndump_steps = [1, \"x\"]\n"),
             {"output.dump_steps", "array of integers"});
  expect_has(error_of("[floor]\nmodel = \"smooth\"\n"),
             {"floor.model = \"smooth\"", "\"particles\", \"analytic\""});
  expect_has(error_of("[neighbor]\nresort = 1\n"),
             {"neighbor.resort = 1", "\"on_rebuild\", \"every_step\", \"never\""});
  expect_has(error_of("contact = 3\n"), {"[contact] must be a table"});
  // The source excerpt comes along.
  expect_has(error_of("[contact]\nmu = \"high\"\n"), {"2 | mu = \"high\""});
}

TEST_F(ConfigTest, NonPositiveSizesAreRejected) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"silo", "width = 0"},
      {"silo", "fill_height = -1"},
      {"silo", "g = 0"},
      {"orifices", "small_width = 0"},
      {"orifices", "large_width = -2"},
      {"orifices", "distance = 0"},
      {"grains", "diameter = 0"},
      {"grains", "density = -1"},
      {"contact", "kn = 0"},
      {"contact", "kt = 0"},
      {"contact", "dt = 0"},
      {"floor", "particle_diameter = 0"},
      {"neighbor", "skin = 0"},
      {"recirculation", "lift = 0"},
      {"recirculation", "depth = -1"},
      {"initial", "ke_threshold = 0"},
      {"initial", "settle_check_every = 0"},
      {"contact", "kn = inf"}};
  for (const auto& [table, line] : cases) {
    const std::string key = table + "." + line.substr(0, line.find(' '));
    const std::string value = line.substr(line.find('=') + 2);
    const std::string msg = error_of("[" + table + "]\n" + line + "\n");
    expect_has(msg, {key + " = " + value, "bad.toml:2:", "> 0"});
  }
  expect_has(error_of("[run]\nsteps = 0\n"), {"run.steps = 0", "bad.toml:2:9", ">= 1"});
  expect_has(error_of("[neighbor]\nblock_w = 0\n"), {"neighbor.block_w = 0", ">= 1"});
}

TEST_F(ConfigTest, NearSkinMustLieBetweenZeroAndTheSkin) {
  expect_has(error_of("[neighbor]\nnear_skin = 0.3\n"),
             {"neighbor.near_skin = 0.3", "bad.toml:2:", "from 0", "neighbor.skin (0.2)"});
  expect_has(error_of("[neighbor]\nnear_skin = -0.01\n"), {"neighbor.near_skin = -0.01"});
  expect_has(error_of("[neighbor]\nskin = 0.1\nnear_skin = 0.15\n"),
             {"neighbor.near_skin = 0.15", "neighbor.skin (0.1)"});
  EXPECT_NO_THROW(load_config(write("ok.toml", "[neighbor]\nnear_skin = 0\n")));
  EXPECT_NO_THROW(load_config(write("ok2.toml", "[neighbor]\nnear_skin = 0.2\n")));
}

TEST_F(ConfigTest, PolydispersityMustBeInUnitInterval) {
  expect_has(error_of("[grains]\npolydispersity = 1.0\n"),
             {"grains.polydispersity = 1", "bad.toml:2:18", "[0, 1)"});
  expect_has(error_of("[grains]\npolydispersity = -0.1\n"),
             {"grains.polydispersity = -0.1", "[0, 1)"});
  EXPECT_NO_THROW(load_config(write("ok.toml", "[grains]\npolydispersity = 0\n")));
}

TEST_F(ConfigTest, NegativeDampingAndFrictionAreRejected) {
  expect_has(error_of("[contact]\ngamma_n = -1\n"), {"contact.gamma_n = -1", ">= 0"});
  expect_has(error_of("[contact]\ngamma_t = -0.5\n"), {"contact.gamma_t = -0.5", ">= 0"});
  expect_has(error_of("[contact]\nmu = -0.1\n"),
             {"bad.toml:2:6", "contact.mu = -0.1", ">= 0", "friction"});
}

TEST_F(ConfigTest, OverlappingOrificesAreRejected) {
  // Small [23, 27], large [26, 34].
  const std::string msg = error_of("[orifices]\ndistance = 5\n");
  expect_has(msg, {"bad.toml:2:12", "orifices.distance = 5", "overlap", "[23, 27]", "[26, 34]",
                   "must exceed (small_width + large_width) / 2 = 6"});
  // Touching spans leave no floor between them.
  expect_has(error_of("[orifices]\ndistance = 6\n"), {"overlap"});
  EXPECT_NO_THROW(load_config(write("ok.toml", "[orifices]\ndistance = 6.5\n")));
}

TEST_F(ConfigTest, OrificeNearASideWallIsRejected) {
  // Largest grain 1.15: the small orifice [0.5, 4.5] is too close to x = 0.
  const std::string msg = error_of("[orifices]\nsmall_centre = 2.5\n");
  expect_has(msg, {"bad.toml:2:16", "orifices.small_centre = 2.5", "orifices.small_width = 4",
                   "small orifice spans [0.5, 4.5]", "largest grain diameter (1.15)",
                   "within [1.15, 188.85]"});
  expect_has(error_of("[orifices]\nsmall_centre = 1\n"), {"spans [-1, 3]"});
  // The large one (at 25 + 162 = 187, span [183, 191]) reaches past x = 190.
  expect_has(error_of("[orifices]\ndistance = 162\n"),
             {"orifices.distance = 162", "large orifice spans [183, 191]"});
  EXPECT_NO_THROW(load_config(write("ok.toml", "[orifices]\nsmall_centre = 3.2\n")));
  EXPECT_NO_THROW(load_config(write("ok2.toml", "[orifices]\ndistance = 155\n")));
}

TEST_F(ConfigTest, TimeStepIsCheckedAgainstTheSmallestContactTime) {
  // Smallest grains d = 0.85: t_c = 8.9e-4 against each other, so t_c/5 = 1.78e-4 and
  // t_c/20 = 4.46e-5.
  expect_has(error_of("[contact]\ndt = 2e-4\n"),
             {"bad.toml:2:6", "contact.dt = 0.0002", "t_c / 5", "against each other"});
  const Config warn = load_config(write("w.toml", "[contact]\ndt = 1e-4\n"));
  ASSERT_EQ(warn.warnings.size(), 1u);
  expect_has(warn.warnings[0], {"contact.dt = 0.0001", "w.toml:2:6", "t_c / 20"});
  EXPECT_TRUE(load_config(write("ok.toml", "[contact]\ndt = 4e-5\n")).warnings.empty());
  // Heavier grains have longer contacts: the same step is fine.
  EXPECT_NO_THROW(load_config(write("h.toml", "[contact]\ndt = 2e-4\n[grains]\ndensity = 100\n")));
  expect_has(error_of("[initial]\nsettle_dt = 1e-3\n"), {"initial.settle_dt = 0.001", "t_c / 5"});
}

TEST_F(ConfigTest, OverdampedContactIsRejected) {
  expect_has(error_of("[contact]\nkn = 1\n"),
             {"contact.gamma_n = 50", "contact.kn = 1", "overdamped"});
}

TEST_F(ConfigTest, ValidatingTwiceKeepsOneWarning) {
  Config c;
  c.contact.dt = 1e-4;
  validate_config(c);
  validate_config(c);
  ASSERT_EQ(c.warnings.size(), 1u);
  expect_has(c.warnings[0], {"contact.dt = 0.0001"});
}

TEST_F(ConfigTest, CodeBuiltConfigIsValidatedWithoutPlaces) {
  Config c;
  c.contact.mu = -1;
  try {
    validate_config(c);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("contact.mu = -1: ", 0), 0u) << msg;
  }
}

TEST_F(ConfigTest, SyntaxErrorGivesFileLineAndColumn) {
  const std::string msg = error_of("[run]\nsteps = = 3\n");
  expect_has(msg, {"bad.toml:2:9", "syntax error", "[error]", "2 | steps = = 3"});
  EXPECT_EQ(msg.rfind((dir_ / "bad.toml").string(), 0), 0u) << msg;
}

TEST_F(ConfigTest, MissingFileIsReported) {
  const std::string path = (dir_ / "none.toml").string();
  try {
    load_config(path);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open config file " + path);
  }
}

TEST_F(ConfigTest, LammpsDataNeedsAnExistingFile) {
  expect_has(error_of("[initial]\nsource = \"lammps_data\"\n"),
             {"bad.toml:2:10", "initial.source = \"lammps_data\"", "initial.data_file"});
  const std::string msg =
      error_of("[initial]\nsource = \"lammps_data\"\ndata_file = \"missing.data\"\n");
  expect_has(msg, {"bad.toml:3:13", "initial.data_file = ", (dir_ / "missing.data").string(),
                   "no such file"});
}

TEST_F(ConfigTest, DataFileIsResolvedAgainstTheConfigFolder) {
  write("sub/start.data", "LAMMPS data\n");
  const Config c = load_config(
      write("sub/a.toml", "[initial]\nsource = \"lammps_data\"\ndata_file = \"start.data\"\n"));
  EXPECT_EQ(c.initial.data_file, (dir_ / "sub" / "start.data").string());
  EXPECT_TRUE(fs::path(c.initial.data_file).is_absolute());
}

TEST_F(ConfigTest, DataFileFromSetIsResolvedAgainstTheWorkingDirectory) {
  write("start.data", "LAMMPS data\n");
  const std::string path = write("sub/a.toml", "[initial]\nsource = \"lammps_data\"\n");
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  Config c;
  EXPECT_NO_THROW(c = load_config(path, {"initial.data_file=start.data"}));
  fs::current_path(old);
  EXPECT_EQ(c.initial.data_file, (fs::canonical(dir_) / "start.data").string());
}

TEST_F(ConfigTest, OverridesAreParsedAsToml) {
  const std::string path = write("a.toml", "[contact]\nmu = 0.1\n[run]\nname = \"file\"\n");
  const Config c = load_config(
      path, {"contact.mu=0.2", "silo.walls = false", "run.name=2024", "output.dump_steps=[1,2]",
             "floor.model=analytic", "initial.data_file=foo.data", "run.steps=1000"});
  EXPECT_EQ(c.contact.mu, 0.2);
  EXPECT_FALSE(c.silo.walls);
  EXPECT_EQ(c.name, "2024");
  EXPECT_EQ(c.output.dump_steps, (std::vector<Step>{1, 2}));
  EXPECT_EQ(c.floor.model, FloorModel::kAnalytic);
  EXPECT_EQ(c.initial.data_file, (fs::current_path() / "foo.data").string());
  EXPECT_EQ(c.steps, 1000);
}

TEST_F(ConfigTest, BadOverridesNameTheOverride) {
  const std::string path = write("a.toml", "[contact]\nmu = 0.1\n");
  const auto error_with = [&](const std::string& set) {
    try {
      load_config(path, {set});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "no ConfigError for --set " << set;
    return std::string();
  };
  expect_has(error_with("contact.mu=-1"), {"--set contact.mu=-1", "contact.mu = -1", ">= 0"});
  expect_has(error_with("contact.friction=0.2"),
             {"--set contact.friction=0.2", "unknown key 'contact.friction'",
              "did you mean 'contact.mu'?"});
  expect_has(error_with("contacts.mu=0.2"),
             {"--set contacts.mu=0.2", "unknown table [contacts]", "did you mean [contact]?"});
  expect_has(error_with("contact.mu"), {"--set contact.mu", "expected key=value"});
  expect_has(error_with("contact.mu=high"),
             {"--set contact.mu=high", "contact.mu = \"high\"", "expected a number"});
}

/// Every field of two configs is equal (bitwise for doubles).
void expect_same(const Config& a, const Config& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.silo.width, b.silo.width);
  EXPECT_EQ(a.silo.fill_height, b.silo.fill_height);
  EXPECT_EQ(a.silo.floor_y, b.silo.floor_y);
  EXPECT_EQ(a.silo.walls, b.silo.walls);
  EXPECT_EQ(a.silo.gravity, b.silo.gravity);
  EXPECT_EQ(a.silo.g, b.silo.g);
  EXPECT_EQ(a.silo.small_width, b.silo.small_width);
  EXPECT_EQ(a.silo.large_width, b.silo.large_width);
  EXPECT_EQ(a.silo.small_centre, b.silo.small_centre);
  EXPECT_EQ(a.silo.distance, b.silo.distance);
  EXPECT_EQ(a.silo.large_open, b.silo.large_open);
  EXPECT_EQ(a.grains.diameter, b.grains.diameter);
  EXPECT_EQ(a.grains.polydispersity, b.grains.polydispersity);
  EXPECT_EQ(a.grains.density, b.grains.density);
  EXPECT_EQ(a.contact.kn, b.contact.kn);
  EXPECT_EQ(a.contact.kt, b.contact.kt);
  EXPECT_EQ(a.contact.gamma_n, b.contact.gamma_n);
  EXPECT_EQ(a.contact.gamma_t, b.contact.gamma_t);
  EXPECT_EQ(a.contact.mu, b.contact.mu);
  EXPECT_EQ(a.contact.dt, b.contact.dt);
  EXPECT_EQ(a.floor.enabled, b.floor.enabled);
  EXPECT_EQ(a.floor.model, b.floor.model);
  EXPECT_EQ(a.floor.particle_diameter, b.floor.particle_diameter);
  EXPECT_EQ(a.initial.source, b.initial.source);
  EXPECT_EQ(a.initial.data_file, b.initial.data_file);
  EXPECT_EQ(a.initial.frozen_type, b.initial.frozen_type);
  EXPECT_EQ(a.initial.ke_threshold, b.initial.ke_threshold);
  EXPECT_EQ(a.initial.settle_time_limit, b.initial.settle_time_limit);
  EXPECT_EQ(a.initial.settle_check_every, b.initial.settle_check_every);
  EXPECT_EQ(a.initial.settle_dt, b.initial.settle_dt);
  EXPECT_EQ(a.initial.packing_fraction, b.initial.packing_fraction);
  EXPECT_EQ(a.recirculation.enabled, b.recirculation.enabled);
  EXPECT_EQ(a.recirculation.depth, b.recirculation.depth);
  EXPECT_EQ(a.recirculation.lift, b.recirculation.lift);
  EXPECT_EQ(a.neighbor.skin, b.neighbor.skin);
  EXPECT_EQ(a.neighbor.block_w, b.neighbor.block_w);
  EXPECT_EQ(a.neighbor.block_h, b.neighbor.block_h);
  EXPECT_EQ(a.neighbor.resort, b.neighbor.resort);
  EXPECT_EQ(a.output.dump_every, b.output.dump_every);
  EXPECT_EQ(a.output.dump_steps, b.output.dump_steps);
  EXPECT_EQ(a.output.dump_frozen, b.output.dump_frozen);
  EXPECT_EQ(a.output.hash_every, b.output.hash_every);
  EXPECT_EQ(a.output.progress_every, b.output.progress_every);
}

TEST_F(ConfigTest, ToTomlRoundTripsBitForBit) {
  write("start.data", "LAMMPS data\n");
  Config c;
  c.name = "round \"trip\" \\ test";
  c.steps = 123456789;
  c.seed = 987654321;
  c.silo.width = 170.0 / 3.0 * 3.0 + 0.1;
  c.silo.fill_height = 80.3;
  c.silo.floor_y = 4.7;
  c.silo.walls = false;
  c.silo.gravity = false;
  c.silo.g = 0.981;
  c.silo.small_centre = 1.0 / 3.0 * 60.0;
  c.silo.distance = 60.0;
  c.silo.large_open = false;
  c.grains.diameter = 0.9;
  c.grains.polydispersity = 0.1;
  c.grains.density = 2.5;
  c.contact.kn = 1.0e6 / 3.0;
  c.contact.kt = 2.0 / 7.0 * c.contact.kn;
  c.contact.gamma_n = 40.0 / 3.0;
  c.contact.gamma_t = 0.5 * c.contact.gamma_n;
  c.contact.mu = 0.35;
  c.contact.dt = 1.0e-5 / 3.0;
  c.floor.enabled = false;
  c.floor.model = FloorModel::kAnalytic;
  c.floor.particle_diameter = 0.125;
  c.initial.source = InitialSource::kLammpsData;
  c.initial.data_file = (dir_ / "start.data").string();
  c.initial.frozen_type = 3;
  c.initial.ke_threshold = 1e-9;
  c.initial.settle_time_limit = 300;
  c.initial.settle_check_every = 0.5;
  c.initial.settle_dt = 2e-6;
  c.initial.packing_fraction = 0.25;
  c.recirculation.enabled = false;
  c.recirculation.depth = 2.5;
  c.recirculation.lift = 3.0;
  c.neighbor.skin = 0.3;
  c.neighbor.block_w = 3;
  c.neighbor.block_h = 4;
  c.neighbor.resort = ResortPolicy::kNever;
  c.output.dump_every = 40000;
  c.output.dump_steps = {0, 7, 123456};
  c.output.dump_frozen = true;
  c.output.hash_every = 0;
  c.output.progress_every = 2.5;
  validate_config(c);
  const std::string text = to_toml(c);
  const Config back = load_config(write("resolved.toml", text));
  expect_same(c, back);
  const std::string again = to_toml(back);
  EXPECT_EQ(again.substr(again.find("[run]")), text.substr(text.find("[run]")));
  // Defaults too, and every key is written.
  const Config defaults;
  expect_same(defaults, load_config(write("defaults.toml", to_toml(defaults))));
  expect_has(to_toml(defaults),
             {"[run]\nname = \"run\"\nsteps = 100000\nseed = 1\n", "[silo]\nwidth = 190.0\n",
              "large = true", "model = \"particles\"", "source = \"sedimentation\"",
              "data_file = \"\"", "resort = \"on_rebuild\"", "dump_steps = []", "dt = 2.5e-05"});
}

}  // namespace
}  // namespace silodem
