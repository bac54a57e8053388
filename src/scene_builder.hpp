#pragma once
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "config.hpp"
#include "particle_store.hpp"
#include "simulation.hpp"

namespace silodem {

/// What sedimentation did (also passed to the progress callback at every check).
struct SettleReport {
  bool ran = false;            // false for a LAMMPS data file
  bool settled = false;        // KE per grain fell below initial.ke_threshold
  Step steps = 0;              // settling steps taken
  double dt = 0;               // settling time step
  double time = 0;             // settling time (tau)
  double ke_per_grain = 0;     // at the last check (m g d)
  std::size_t grains = 0;      // mobile grains
  std::size_t floor = 0;       // frozen floor particles after the plugs were removed
  std::size_t plugs = 0;       // frozen particles removed to open the orifices
  long exits = 0;              // grains that left through a plugged orifice (must be 0)
  double column_height = 0;    // height of the dilute column the grains started in (d)
};

/// Called at every settling check.
using SettleProgress = std::function<void(const SettleReport&)>;

/// Sedimentation did not reach the kinetic-energy threshold in time (or leaked grains).
struct SettleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The state a run starts from and the fixed rectangle its cell grid covers.
struct InitialState {
  ParticleStore store;  // in id order
  Domain domain;
  SettleReport settle;
};

/// The dynamics of a run of this config on this grid.
SimParams sim_params(const Config& c, const Domain& d);

/// The cell-grid rectangle of a generated scene, from the config alone (not the state).
Domain scene_domain(const Config& c);

/// The frozen floor row x = k * spacing (k = 0, 1, ... while x < width) at y = floor_y;
/// without `plugged`, the particles with |x - c| <= D/2 of an orifice are left out.
std::vector<ParticleStore::Record> make_floor(const Config& c, bool plugged, ParticleId first_id);

/// Number of grains that settles to about silo.fill_height (2-D random packing 0.82).
std::size_t fill_grain_count(const Config& c);

/// Height of the dilute column that holds the fill at initial.packing_fraction.
double fill_column_height(const Config& c);

/// Dilute non-overlapping grains (ids 1..N) by random sequential placement in the column.
std::vector<ParticleStore::Record> make_fill(const Config& c);

/// Throws ConfigError if the sedimentation fill cannot be built (fast: does not settle).
void check_sedimentation(const Config& c);

/// initial.data_file resolved against the folder of the config file.
std::string data_file_path(const Config& c);

/// The initial state: a LAMMPS data file or sedimentation with plugged orifices, then opened.
InitialState make_initial_state(const Config& c, const SettleProgress& progress = {});

}  // namespace silodem
