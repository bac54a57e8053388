// Runs the real silodem binary (SILODEM_BINARY) on small configs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config.hpp"
#include "lammps_io.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

/// Runs `silodem ARGS` in folder `cwd`.
Result run_silodem(const fs::path& cwd, const std::string& args) {
  const std::string cmd =
      "cd '" + cwd.string() + "' && '" + std::string(SILODEM_BINARY) + "' " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  return out;
}

/// A sedimentation scene that settles in about a second.
constexpr const char* kTinyConfig = R"([run]
name = "tiny"
steps = 400
seed = 3

[neighbor]
parallel_min_particles = 0

[silo]
width = 12.0
fill_height = 5.0

[orifices]
small_centre = 3.5
small_width = 3.0
distance = 5.0
large_width = 3.0

[initial]
packing_fraction = 0.45
settle_dt = 1e-4
settle_time_limit = 60.0
ke_threshold = 1e-6

[output]
hash_every = 100
dump_every = 200
progress_every = 0.5
)";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("silodem_cli_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  /// Every entry of the test folder.
  std::vector<std::string> entries() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  fs::path dir_;
};

TEST_F(Cli, BadConfigExitsNonZeroNamesTheKeyAndCreatesNothing) {
  write("bad.toml", "[contact]\nmu = -0.1\n");
  const Result r = run_silodem(dir_, "run bad.toml");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("contact.mu"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.toml:2"), std::string::npos) << r.output;
  EXPECT_EQ(entries(), std::vector<std::string>{"bad.toml"});  // no runs/

  const Result out = run_silodem(dir_, "run bad.toml --out here");
  EXPECT_NE(out.code, 0);
  EXPECT_EQ(entries(), std::vector<std::string>{"bad.toml"});
}

TEST_F(Cli, BadOverrideAndMissingFileFailBeforeAnythingIsCreated) {
  write("ok.toml", "[run]\nsteps = 10\n");
  const Result r = run_silodem(dir_, "run ok.toml --set contact.friction=0.2 --out x");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("contact.friction"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("contact.mu"), std::string::npos) << r.output;
  const Result m = run_silodem(dir_, "run missing.toml");
  EXPECT_NE(m.code, 0);
  EXPECT_NE(m.output.find("missing.toml"), std::string::npos) << m.output;
  const Result d = run_silodem(
      dir_, "run ok.toml --set initial.source=lammps_data --set initial.data_file=none.data");
  EXPECT_NE(d.code, 0);
  EXPECT_NE(d.output.find("initial.data_file"), std::string::npos) << d.output;
  EXPECT_EQ(entries(), std::vector<std::string>{"ok.toml"});
}

TEST_F(Cli, TinyRunWritesConfigLogHashesAndDumps) {
  write("tiny.toml", kTinyConfig);
  const Result r = run_silodem(dir_, "run tiny.toml --out out --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("threads: 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("settled"), std::string::npos) << r.output;

  // The resolved config reads back to the same run.
  const fs::path out = dir_ / "out";
  ASSERT_TRUE(fs::exists(out / "config.resolved.toml"));
  const Config c = load_config((out / "config.resolved.toml").string());
  EXPECT_EQ(c.name, "tiny");
  EXPECT_EQ(c.steps, 400);
  EXPECT_EQ(c.seed, 3u);
  EXPECT_EQ(c.silo.width, 12.0);

  // The log holds the terminal lines and a hash line every 100 steps.
  const std::string log = read_text(out / "log.txt");
  const auto hashes = lines_starting(log, "hash step=");
  ASSERT_EQ(hashes.size(), 5u) << log;
  for (int k = 0; k < 5; ++k) {
    const std::string head = "hash step=" + std::to_string(100 * k) + " ";
    EXPECT_EQ(hashes[k].rfind(head, 0), 0u) << hashes[k];
    EXPECT_EQ(hashes[k].size(), head.size() + 16) << hashes[k];
  }
  EXPECT_NE(log.find("settled"), std::string::npos);
  EXPECT_NE(log.find("exits: small"), std::string::npos);
  EXPECT_NE(log.find("final state hash step=400"), std::string::npos);

  // Dumps at steps 0, 200 and 400, every grain.
  const auto frames = read_lammps_dump((out / "dump.lammpstrj").string());
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].step, 0);
  EXPECT_EQ(frames[2].step, 400);
  EXPECT_EQ(frames[1].atoms.size(), 62u);

  // Same bits on one thread: the same hash lines.
  const Result one = run_silodem(dir_, "run tiny.toml --out one --threads 1");
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_NE(one.output.find("threads: 1"), std::string::npos);
  EXPECT_EQ(lines_starting(read_text(dir_ / "one" / "log.txt"), "hash step="), hashes);
}

TEST_F(Cli, DefaultRunDirectoryAndNoReuse) {
  write("tiny.toml", kTinyConfig);
  const Result r = run_silodem(dir_, "run tiny.toml --threads 1 --set run.steps=20 --set run.name=\\\"small\\\"");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::is_directory(dir_ / "runs"));
  std::vector<fs::path> runs;
  for (const auto& e : fs::directory_iterator(dir_ / "runs")) runs.push_back(e.path());
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].filename().string().rfind("small-", 0), 0u) << runs[0];
  EXPECT_TRUE(fs::exists(runs[0] / "log.txt"));
  EXPECT_TRUE(fs::exists(runs[0] / "config.resolved.toml"));

  // An --out folder that already holds files is refused and left alone.
  const Result again = run_silodem(dir_, "run tiny.toml --out " + runs[0].string());
  EXPECT_NE(again.code, 0);
  EXPECT_NE(again.output.find("not empty"), std::string::npos) << again.output;
}

TEST_F(Cli, ReferenceConfigReproducesTheLammpsTrace) {
  const std::string config = std::string(SILODEM_SOURCE_DIR) + "/configs/reference/lammps_w40_mu0.1.toml";
  const Result r = run_silodem(dir_, "run '" + config + "' --out ref");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto got = read_lammps_dump((dir_ / "ref" / "dump.lammpstrj").string());
  const auto want = read_lammps_dump(test::data_path("trace_w40_mu0.1_N2000.dump"));
  ASSERT_EQ(got.size(), 2u);
  ASSERT_EQ(want.size(), 3u);
  for (std::size_t k = 0; k < 2; ++k) {
    const DumpFrame& g = got[k];
    const DumpFrame& w = want[k + 1];
    ASSERT_EQ(g.step, w.step);
    ASSERT_EQ(g.atoms.size(), w.atoms.size());
    double dx = 0, dv = 0;
    for (const auto& [id, a] : w.atoms) {
      const auto it = g.atoms.find(id);
      ASSERT_NE(it, g.atoms.end()) << id;
      const auto& b = it->second;
      dx = std::max({dx, std::abs(a[0] - b[0]), std::abs(a[1] - b[1])});
      dv = std::max({dv, std::abs(a[2] - b[2]), std::abs(a[3] - b[3]), std::abs(a[4] - b[4])});
    }
    EXPECT_LT(dx, 1e-12) << "step " << g.step;
    EXPECT_LT(dv, 1e-9) << "step " << g.step;
  }
}

}  // namespace
}  // namespace silodem
