#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "simulation.hpp"

namespace silodem {

/// Where the initial state comes from.
enum class InitialSource { kSedimentation, kLammpsData };

/// [silo] and [orifices]: the geometry of the two-orifice silo (lengths in d).
struct SiloConfig {
  double width = 190.0;        // silo.width: side walls at x = 0 and x = width
  double fill_height = 85.0;   // silo.fill_height: height of the settled packing above the floor
  double floor_y = 5.0;        // silo.floor_y: centre line of the floor
  bool walls = true;           // silo.walls
  bool gravity = true;         // silo.gravity
  double g = 1.0;              // silo.g
  // orifices.*
  double small_width = 4.0;    // D2
  double large_width = 8.0;    // D1
  double small_centre = 25.0;  // x of the small orifice's centre
  double distance = 140.0;     // w: centre-to-centre distance (large at small_centre + w)
  bool large_open = true;      // orifices.large: false models the silo without the large orifice
};

/// [grains]
struct GrainConfig {
  double diameter = 1.0;        // mean diameter d
  double polydispersity = 0.15; // diameters uniform in [d (1 - p), d (1 + p)], p in [0, 1)
  double density = 1.0;
};

/// [floor]
struct FloorConfig {
  bool enabled = true;
  FloorModel model = FloorModel::kParticles;  // "particles" (paper) or "analytic"
  double particle_diameter = 0.1;
};

/// [initial]: sedimentation fill or a LAMMPS data file.
struct InitialConfig {
  InitialSource source = InitialSource::kSedimentation;
  std::string data_file;          // initial.data_file (absolute once loaded; see load_config)
  int frozen_type = 2;            // initial.frozen_type: LAMMPS atom type of the floor
  // Sedimentation.
  double ke_threshold = 1e-8;     // initial.ke_threshold: settle until KE per grain < this (m g d)
  double settle_time_limit = 200; // initial.settle_time_limit (tau): fail clearly beyond it
  double settle_check_every = 0.25;  // initial.settle_check_every (tau)
  double settle_dt = 0;           // initial.settle_dt: 0 = contact.dt
  double packing_fraction = 0.3;  // initial.packing_fraction: area fraction of the dilute set
};

/// [output]
struct OutputConfig {
  Step dump_every = 0;            // output.dump_every: LAMMPS text dump interval (0: none)
  std::vector<Step> dump_steps;   // output.dump_steps: extra steps to dump
  bool dump_frozen = false;       // output.dump_frozen
  Step hash_every = 10000;        // output.hash_every: state hash in the log (0: none)
  double progress_every = 5.0;    // output.progress_every: seconds between progress lines
};

/// [jam]: the online jam detector.
struct JamConfig {
  double t_quiet = 1.0;        // jam.t_quiet (tau): no exit for this long means jammed
  bool all_orifices = false;   // jam.all_orifices: also track the large orifice
};

/// [probe]: mean and rms velocity in a box above the small orifice (scene.md).
struct ProbeConfig {
  double interval = 0.25;      // probe.interval (tau) between snapshots
  double box = 10.0;           // probe.box: side of the square box (d)
  double height = 10.0;        // probe.height: box centre above the floor line (d)
};

/// [checkpoint]: rolling HDF5 checkpoints.
struct CheckpointConfig {
  double every = 10.0;         // checkpoint.every (tau; 0: only at the end and on a signal)
  int keep = 3;                // checkpoint.keep: rolling checkpoints kept (event ones always)
};

/// The whole validated configuration of one run.
struct Config {
  std::string source_path;  // the file it was read from ("" if built in code)
  std::string name = "run"; // run.name
  Step steps = 100000;      // run.steps
  std::uint64_t seed = 1;   // run.seed
  SiloConfig silo;
  GrainConfig grains;
  HookeParams contact;      // contact.kn, kt, gamma_n, gamma_t, mu, dt
  FloorConfig floor;
  InitialConfig initial;
  RecirculationParams recirculation;  // recirculation.enabled, depth, lift
  NeighborParams neighbor;            // neighbor.skin, block_w, block_h, resort
  OutputConfig output;
  JamConfig jam;
  ProbeConfig probe;
  CheckpointConfig checkpoint;
  std::vector<std::string> warnings;  // non-fatal findings (e.g. a large time step)

  /// The orifices in x order (the small one is index 0 of the scene's list).
  std::vector<Orifice> orifices() const;
  /// The scene's static geometry.
  SceneGeometry scene() const;
};

/// A configuration error: message names the key, the value, the place and what is allowed.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads, overrides (`key=value` in TOML syntax, dotted keys) and validates a config file.
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});
/// Validates a config (also used for configs built in code). Throws ConfigError.
void validate_config(Config& c);
/// The resolved config as TOML (every key with its value), for the run directory.
std::string to_toml(const Config& c);

}  // namespace silodem
