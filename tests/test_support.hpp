#pragma once
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "lammps_io.hpp"
#include "simulation.hpp"

namespace silodem::test {

/// Bitwise equality of two arrays, whatever their allocators (NaN-safe, -0 != +0).
template <class T, class A, class B>
bool same_bits(const std::vector<T, A>& a, const std::vector<T, B>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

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

/// Largest deviation of the mobile grains from a dump frame, per quantity.
struct FrameDeviation {
  double pos = 0, vel = 0, spin = 0;
  std::size_t matched = 0;  // grains found in the frame
};

/// Compares every mobile grain of the store with the frame (by id).
inline FrameDeviation deviation_from(const ParticleStore& s, const DumpFrame& f) {
  FrameDeviation d;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.frozen[i]) continue;
    const auto it = f.atoms.find(s.id[i]);
    if (it == f.atoms.end()) continue;
    const auto& r = it->second;
    d.pos = std::max({d.pos, std::abs(s.x[i] - r[0]), std::abs(s.y[i] - r[1])});
    d.vel = std::max({d.vel, std::abs(s.vx[i] - r[2]), std::abs(s.vy[i] - r[3])});
    d.spin = std::max(d.spin, std::abs(s.omega[i] - r[4]));
    ++d.matched;
  }
  return d;
}

}  // namespace silodem::test
