#pragma once
#include <string>

#include "lammps_io.hpp"
#include "simulation.hpp"

namespace silodem::test {

/// Path of a file in tests/data.
inline std::string data_path(const std::string& name) {
  return std::string(SILODEM_TEST_DATA) + "/" + name;
}

/// The shared LAMMPS reference scene (silo_trace.in): W = 90, mu = 0.1, walls, gravity,
/// frozen floor from the data file, no recirculation, LAMMPS's skin 0.2.
inline SimParams reference_params(const LammpsData& d, double mu = 0.1) {
  SimParams p;
  p.contact.mu = mu;
  p.scene.width = 90.0;
  p.scene.floor = true;
  p.scene.floor_model = FloorModel::kParticles;
  p.scene.orifices = {{25.0, 4.0}, {65.0, 8.0}};
  p.domain = {d.xlo, d.xhi, d.ylo, d.yhi};
  p.recirculation.enabled = false;
  return p;
}

inline ParticleStore store_from(const LammpsData& d) {
  ParticleStore s;
  s.reserve(d.atoms.size());
  for (const auto& a : d.atoms) s.add(a);
  return s;
}

}  // namespace silodem::test
