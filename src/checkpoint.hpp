#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "particle_store.hpp"
#include "simulation.hpp"
#include "types.hpp"

namespace silodem {

/// Version of the checkpoint layout written by this build (the only one it reads).
inline constexpr int kCheckpointFormatVersion = 1;

/// The whole state of a run at the end of one step, enough to continue it bit for bit.
///
/// File layout (HDF5): root attributes format_version, step, time, seed, config_hash,
/// state_hash, checksum; dataset /config_toml (string); group /particles (attribute count,
/// one 1-D dataset per store array, storage order); /contacts/pairs (P x 2 int64 ids) and
/// /contacts/history (P x 2 float64); /extra/f64/<name> and /extra/i64/<name>.
struct CheckpointData {
  int format_version = kCheckpointFormatVersion;
  Step step = 0;
  double time = 0;  // step * dt, for readers of the file
  std::uint64_t seed = 0;
  std::uint64_t config_hash = 0;
  std::string config_toml;  // the resolved config, so that a resume can rebuild the run
  ParticleStore store;      // every array, in storage order
  std::vector<std::array<ParticleId, 2>> pairs;  // (row owner id, partner id) of each history
  std::vector<std::array<double, 2>> history;    // s of pairs[q], seen from pairs[q][0]
  std::uint64_t state_hash = 0;                  // state_hash() at `step`, checked on restore
  std::map<std::string, std::vector<double>> extra_f64;        // observers' named state
  std::map<std::string, std::vector<std::int64_t>> extra_i64;  // observers' named state
  std::string source;  // file it was read from ("" if captured in memory; not stored)
};

/// A checkpoint that cannot be written, read or restored; the message names the file.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The state of sim after its last step, with the run's identity.
CheckpointData capture_checkpoint(const Simulation& sim, std::uint64_t seed,
                                  std::uint64_t config_hash, const std::string& config_toml);

/// Replaces sim's state by the checkpoint's (sim keeps its SimParams); throws CheckpointError
/// if the restored state hash differs from the saved one.
void restore_checkpoint(Simulation& sim, const CheckpointData& data);

/// XXH3-64 of every stored value in the fixed layout order (the file's checksum attribute).
std::uint64_t checkpoint_checksum(const CheckpointData& data);

/// Writes path atomically: path.tmp, flush, fsync, rename over path, fsync the folder.
void write_checkpoint(const std::string& path, const CheckpointData& data);

/// Reads and verifies a checkpoint; throws CheckpointError naming the file and the fault.
CheckpointData read_checkpoint(const std::string& path);

/// Path of the checkpoint of `step` in dir: dir/checkpoint-<step, 12 digits>.h5.
std::string checkpoint_path(const std::string& dir, Step step);

/// Checkpoint files in dir (see checkpoint_path), oldest step first; empty if dir is absent.
std::vector<std::string> list_checkpoints(const std::string& dir);

/// The newest checkpoint in dir that reads and verifies; the refusal message of every newer
/// one that does not is appended to *refused (if given).
std::optional<std::pair<std::string, CheckpointData>> newest_valid_checkpoint(
    const std::string& dir, std::vector<std::string>* refused = nullptr);

}  // namespace silodem
