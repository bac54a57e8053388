#include "checkpoint.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hdf5_handle.hpp"
#include "state_hash.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;

constexpr Step kWarmSteps = 300;
constexpr Step kMoreSteps = 500;
constexpr std::uint64_t kSeed = 42, kConfigHash = 0x0123456789abcdefULL;
const std::string kConfigToml = "[run]\nname = \"checkpoint_test\"\nseed = 42\n";

using test::same_bits;

/// Every array of two stores, bitwise.
void expect_same_store(const ParticleStore& a, const ParticleStore& b) {
  EXPECT_TRUE(same_bits(a.id, b.id));
  EXPECT_TRUE(same_bits(a.frozen, b.frozen));
  EXPECT_TRUE(same_bits(a.exited, b.exited));
  for (auto m : {&ParticleStore::x, &ParticleStore::y, &ParticleStore::vx, &ParticleStore::vy,
                 &ParticleStore::omega, &ParticleStore::fx, &ParticleStore::fy,
                 &ParticleStore::torque, &ParticleStore::radius, &ParticleStore::mass,
                 &ParticleStore::inv_mass, &ParticleStore::inv_inertia, &ParticleStore::wall_sx,
                 &ParticleStore::wall_sy, &ParticleStore::floor_sx, &ParticleStore::floor_sy,
                 &ParticleStore::x_build, &ParticleStore::y_build})
    EXPECT_TRUE(same_bits(a.*m, b.*m));
}

/// Reads the file and returns the refusal message ("" if it was accepted).
std::string refusal(const std::string& path) {
  try {
    read_checkpoint(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

void flip_byte(const std::string& path, std::uint64_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.get(c);
  f.seekp(static_cast<std::streamoff>(offset));
  f.put(static_cast<char>(c ^ 0x5a));
}

/// File offset of a contiguous dataset's raw data.
std::uint64_t data_offset(const std::string& path, const char* dataset) {
  Hdf5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Hdf5Handle d(H5Dopen2(file.get(), dataset, H5P_DEFAULT), H5Dclose);
  return H5Dget_offset(d.get());
}

/// The reference scene after kWarmSteps steps (with contact history), shared by the tests.
class CheckpointTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
    params_ = std::make_unique<SimParams>(test::reference_params(d));
    warm_ = std::make_unique<Simulation>(*params_, test::store_from(d));
    initial_store_ = std::make_unique<ParticleStore>(warm_->store());
    warm_->setup();
    for (Step s = 0; s < kWarmSteps; ++s) warm_->step();
    dir_ = (fs::temp_directory_path() / ("silodem_checkpoint_test_" + std::to_string(::getpid())))
               .string();
    fs::create_directories(dir_);
    data_ = std::make_unique<CheckpointData>(
        capture_checkpoint(*warm_, kSeed, kConfigHash, kConfigToml));
    data_->extra_f64["jam.last_flow_time"] = {1.5, -0.0, 3.25};
    data_->extra_i64["rng.counters"] = {7, 1LL << 40};
    data_->extra_i64["exits.empty"] = {};
    good_ = checkpoint_path(dir_, kWarmSteps);
    write_checkpoint(good_, *data_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    warm_.reset();
    data_.reset();
  }

  /// A copy of the good checkpoint under a new name in the test folder.
  static std::string copy_of_good(const std::string& name) {
    const std::string p = (fs::path(dir_) / name).string();
    fs::copy_file(good_, p, fs::copy_options::overwrite_existing);
    return p;
  }
  /// A Simulation as a resume would construct it: same params, the run's initial store.
  static Simulation fresh_simulation() { return Simulation(*params_, *initial_store_); }

  static inline std::unique_ptr<SimParams> params_;
  static inline std::unique_ptr<Simulation> warm_;
  static inline std::unique_ptr<ParticleStore> initial_store_;
  static inline std::unique_ptr<CheckpointData> data_;
  static inline std::string dir_, good_;
};

TEST_F(CheckpointTest, CapturesContactHistoryById) {
  ASSERT_GT(data_->pairs.size(), 100u) << "the warm-up should leave lasting contacts";
  ASSERT_EQ(data_->pairs.size(), data_->history.size());
  EXPECT_EQ(data_->step, kWarmSteps);
  EXPECT_EQ(data_->state_hash, state_hash(warm_->store(), warm_->list(), warm_->step_count()));
}

TEST_F(CheckpointTest, RoundTripKeepsEveryValueBitwise) {
  EXPECT_TRUE(fs::exists(good_));
  EXPECT_FALSE(fs::exists(good_ + ".tmp"));
  const CheckpointData r = read_checkpoint(good_);
  EXPECT_EQ(r.source, good_);
  EXPECT_EQ(r.format_version, kCheckpointFormatVersion);
  EXPECT_EQ(r.step, data_->step);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r.time), std::bit_cast<std::uint64_t>(data_->time));
  EXPECT_EQ(r.seed, kSeed);
  EXPECT_EQ(r.config_hash, kConfigHash);
  EXPECT_EQ(r.config_toml, kConfigToml);
  EXPECT_EQ(r.state_hash, data_->state_hash);
  expect_same_store(r.store, data_->store);
  EXPECT_EQ(r.pairs, data_->pairs);
  ASSERT_EQ(r.history.size(), data_->history.size());
  EXPECT_EQ(0, std::memcmp(r.history.data(), data_->history.data(),
                           r.history.size() * sizeof(r.history[0])));
  ASSERT_EQ(r.extra_f64.size(), 1u);
  EXPECT_TRUE(
      same_bits(r.extra_f64.at("jam.last_flow_time"), data_->extra_f64.at("jam.last_flow_time")));
  EXPECT_EQ(r.extra_i64, data_->extra_i64);
  EXPECT_EQ(checkpoint_checksum(r), checkpoint_checksum(*data_));
}

TEST_F(CheckpointTest, RestartFromFileIsBitExact) {
  const auto t0 = std::chrono::steady_clock::now();
  Simulation original = *warm_;
  Simulation restored = fresh_simulation();
  restore_checkpoint(restored, read_checkpoint(good_));
  ASSERT_EQ(restored.step_count(), kWarmSteps);
  expect_same_store(restored.store(), original.store());
  for (Step s = 0; s < kMoreSteps; ++s) {
    original.step();
    restored.step();
    if ((s + 1) % 100 != 0) continue;
    ASSERT_EQ(hash_hex(state_hash(restored.store(), restored.list(), restored.step_count())),
              hash_hex(state_hash(original.store(), original.list(), original.step_count())))
        << "after " << s + 1 << " steps from the restart";
  }
  expect_same_store(restored.store(), original.store());
  // The Verlet list is a function of the build positions. The near lists may differ (filtered
  // at other times), which changes no result: the hashes above.
  EXPECT_EQ(restored.candidates().partner, original.candidates().partner);
  std::printf("restart: %zu grains, %zu histories, %lld + %lld steps bitwise equal (%.2f s)\n",
              original.store().mobile_count(), data_->pairs.size(),
              static_cast<long long>(kWarmSteps), static_cast<long long>(kMoreSteps),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

TEST_F(CheckpointTest, RestartAtAnotherThreadCountIsBitExact) {
  constexpr Step kSteps = 200;
  Simulation original = *warm_;
  for (Step s = 0; s < kSteps; ++s) original.step();
  const std::uint64_t want = state_hash(original.store(), original.list(), original.step_count());
  const CheckpointData saved = read_checkpoint(good_);
  const int threads = omp_get_max_threads();
  for (const int n : {1, 3}) {
    Simulation restored = fresh_simulation();
    restore_checkpoint(restored, saved);
    omp_set_num_threads(n);
    for (Step s = 0; s < kSteps; ++s) restored.step();
    omp_set_num_threads(threads);
    EXPECT_EQ(hash_hex(state_hash(restored.store(), restored.list(), restored.step_count())),
              hash_hex(want))
        << "written at " << threads << " threads, resumed at " << n;
  }
}

TEST_F(CheckpointTest, RestoreRefusesAStateThatDoesNotHashAsSaved) {
  CheckpointData bad = read_checkpoint(good_);
  bad.state_hash ^= 1;
  Simulation sim = fresh_simulation();
  const std::uint64_t before = state_hash(sim.store(), sim.list(), sim.step_count());
  try {
    restore_checkpoint(sim, bad);
    FAIL() << "restore accepted a wrong state hash";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(good_), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("state hash"), std::string::npos) << e.what();
  }
  EXPECT_EQ(state_hash(sim.store(), sim.list(), sim.step_count()), before) << "sim was changed";
}

TEST_F(CheckpointTest, TruncatedFileIsRefused) {
  const std::string p = copy_of_good("truncated.h5");
  fs::resize_file(p, fs::file_size(p) / 2);
  const std::string msg = refusal(p);
  std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST_F(CheckpointTest, FlippedDataByteFailsTheChecksum) {
  const std::string p = copy_of_good("flipped_data.h5");
  const std::uint64_t at = data_offset(p, "/particles/vx") + 8 * 123 + 3;
  flip_byte(p, at);
  const std::string msg = refusal(p);
  std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("checksum mismatch (stored "), std::string::npos) << msg;
}

TEST_F(CheckpointTest, FlippedByteAnywhereIsRefused) {
  // The middle (raw data), then a sweep of the metadata at both ends of the file.
  const std::uint64_t size = fs::file_size(good_);
  std::vector<std::uint64_t> offsets = {size / 2};
  for (std::uint64_t k = 0; k < 2048; k += 13) offsets.insert(offsets.end(), {k, size - 1 - k});
  const std::string p = (fs::path(dir_) / "flipped.h5").string();
  std::size_t by_checksum = 0;
  for (const std::uint64_t at : offsets) {
    fs::copy_file(good_, p, fs::copy_options::overwrite_existing);
    flip_byte(p, at);
    const std::string msg = refusal(p);
    if (at == size / 2)
      std::printf("middle byte %llu: %s\n", static_cast<unsigned long long>(at), msg.c_str());
    EXPECT_NE(msg.find("checkpoint " + p + ": "), std::string::npos)
        << "byte " << at << ": " << msg;
    by_checksum += msg.find("checksum mismatch") != std::string::npos;
  }
  std::printf("%zu flipped bytes refused (%zu by the checksum, the rest by HDF5 or the layout)\n",
              offsets.size(), by_checksum);
}

TEST_F(CheckpointTest, UnsupportedFormatVersionIsRefused) {
  CheckpointData future = *data_;
  future.format_version = 2;
  const std::string p = (fs::path(dir_) / "future.h5").string();
  write_checkpoint(p, future);
  const std::string msg = refusal(p);
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("format version 2 not supported (supported: 1)"), std::string::npos) << msg;
}

TEST_F(CheckpointTest, MissingDatasetIsRefused) {
  const std::string p = copy_of_good("missing.h5");
  {
    Hdf5Handle file(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(H5Ldelete(file.get(), "/particles/vx", H5P_DEFAULT), 0);
  }
  const std::string msg = refusal(p);
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing dataset /particles/vx"), std::string::npos) << msg;
}

TEST_F(CheckpointTest, ShortDatasetIsRefused) {
  const std::string p = copy_of_good("short.h5");
  {
    Hdf5Handle file(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(H5Ldelete(file.get(), "/particles/vy", H5P_DEFAULT), 0);
    const hsize_t n = 3;
    const double v[3] = {1, 2, 3};
    Hdf5Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Hdf5Handle d(H5Dcreate2(file.get(), "/particles/vy", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
    ASSERT_GE(H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v), 0);
  }
  const std::string msg = refusal(p);
  EXPECT_NE(msg.find(p), std::string::npos) << msg;
  EXPECT_NE(msg.find(fmt::format("dataset /particles/vy has 3 elements, expected {}",
                                 data_->store.size())),
            std::string::npos)
      << msg;
}

TEST_F(CheckpointTest, AbsentAndForeignFilesAreRefused) {
  const std::string absent = (fs::path(dir_) / "absent.h5").string();
  EXPECT_NE(refusal(absent).find("checkpoint " + absent + ": cannot open"), std::string::npos)
      << refusal(absent);
  const std::string text = (fs::path(dir_) / "text.h5").string();
  std::ofstream(text) << "not a checkpoint\n";
  EXPECT_NE(refusal(text).find("checkpoint " + text + ": not an HDF5 file"), std::string::npos)
      << refusal(text);
}

TEST_F(CheckpointTest, FailedWriteLeavesTheOldFileAndNoTemporary) {
  const std::string p = copy_of_good("kept.h5");
  CheckpointData bad = *data_;
  bad.extra_i64["no/slashes"] = {1};
  EXPECT_THROW(write_checkpoint(p, bad), CheckpointError);
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_EQ(refusal(p), "");
  const std::string nowhere = (fs::path(dir_) / "no_such_folder" / "c.h5").string();
  EXPECT_THROW(write_checkpoint(nowhere, *data_), CheckpointError);
  EXPECT_FALSE(fs::exists(nowhere + ".tmp"));
}

TEST_F(CheckpointTest, NewestValidSkipsACorruptedNewestFile) {
  const std::string run = (fs::path(dir_) / "run").string();
  fs::create_directories(run);
  CheckpointData older = *data_;
  older.step = 100;  // any valid checkpoint; only the step in the name and file differ
  write_checkpoint(checkpoint_path(run, 100), older);
  write_checkpoint(checkpoint_path(run, kWarmSteps), *data_);
  const std::string newest = checkpoint_path(run, 5000);
  fs::copy_file(good_, newest);
  fs::resize_file(newest, fs::file_size(newest) / 2);
  std::ofstream(checkpoint_path(run, 9000) + ".tmp") << "partial";
  std::ofstream((fs::path(run) / "notes.txt").string()) << "x";

  const std::vector<std::string> all = list_checkpoints(run);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0], checkpoint_path(run, 100));
  EXPECT_EQ(all[2], newest);
  EXPECT_EQ(fs::path(all[1]).filename(), "checkpoint-000000000300.h5");

  std::vector<std::string> refused;
  const auto found = newest_valid_checkpoint(run, &refused);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->first, checkpoint_path(run, kWarmSteps));
  EXPECT_EQ(found->second.step, kWarmSteps);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(refused[0].find(newest), std::string::npos) << refused[0];
  EXPECT_FALSE(newest_valid_checkpoint((fs::path(run) / "empty").string()).has_value());
}

}  // namespace
}  // namespace silodem
