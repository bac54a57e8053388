#pragma once
#include <map>
#include <string>
#include <vector>

#include "particle_store.hpp"
#include "types.hpp"

namespace silodem {

/// Contents of a LAMMPS data file (atom_style sphere) that silodem uses.
struct LammpsData {
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  std::vector<ParticleStore::Record> atoms;  // in file order; `frozen` from frozen_type
  std::vector<int> types;
};

/// Reads `Atoms # sphere` (id type diameter density x y z ix iy iz) and `Velocities`
/// (id vx vy vz wx wy wz). Atoms of type frozen_type are frozen. Throws std::runtime_error
/// naming the file and line on malformed input.
LammpsData read_lammps_data(const std::string& path, int frozen_type);

/// Writes a LAMMPS data file (atom_style sphere, full precision) that read_lammps_data and
/// LAMMPS's read_data accept: grains are type 1, frozen particles frozen_type. Atomic (temp
/// file and rename).
void write_lammps_data(const std::string& path, const ParticleStore& s, double xlo, double xhi,
                       double ylo, double yhi, int frozen_type, const std::string& title);

/// One frame of a LAMMPS text dump with columns id x y vx vy omegaz.
struct DumpFrame {
  Step step = 0;
  std::map<ParticleId, std::array<double, 5>> atoms;  // id -> x y vx vy omegaz
};

/// Reads every frame of a dump written with `id x y vx vy omegaz` columns.
std::vector<DumpFrame> read_lammps_dump(const std::string& path);

/// Appends one frame (mobile grains, or all particles, sorted by id, 17 significant digits).
void write_lammps_dump_frame(std::ostream& out, const ParticleStore& s, Step step, double xlo,
                             double xhi, double ylo, double yhi, bool include_frozen);

}  // namespace silodem
