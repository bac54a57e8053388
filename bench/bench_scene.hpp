#pragma once
// Benchmark scenes: the shared LAMMPS reference state, tiled side by side to reach any size.
#include <map>
#include <stdexcept>
#include <string>

#include "lammps_io.hpp"
#include "simulation.hpp"

namespace silodem::bench {

/// The reference data file shipped with the tests.
inline std::string reference_data() {
  return std::string(SILODEM_SOURCE_DIR) + "/tests/data/settled_w40_mu0.1.data";
}

/// `copies` copies of the reference silo (90 d wide) side by side, each with its two orifices;
/// ids stay unique. The walls bound the whole row: without walls between them the copies,
/// each settled against its own, rearrange where they meet and lose contacts within a few
/// hundred steps (bench/RESULTS.md, 2026-12-25 from 15:06 UTC), so beyond the first steps a
/// tiled scene is looser and cheaper per particle than the reference. It serves for sizes
/// (memory, phases over a few steps), not for the cost or scaling of the reference's step.
/// `data` may name another settled state of the same orifice layout (small 4 d orifice at x = 25, large 8 d one at x = 65: any w = 40
/// silo, such as the paper's 190 d wide one); its box gives the silo width.
/// With analytic_floor, the frozen floor particles are dropped and the analytic floor (plane at
/// the particles' top, y = 5.05, with the same orifice edges) takes their place.
/// With x_max > 0 (one copy only), the silo is cut at x_max: the particles with x + R <= x_max
/// stay, the right wall moves there and the orifices beyond it go (a narrower silo of the same
/// packing, for the cost of the step against its size). near_skin: NeighborParams::near_skin.
inline Simulation tiled_reference(int copies, int block_w = 2, int block_h = 0,
                                  double skin = 0.2, bool analytic_floor = false,
                                  double mu = 0.1, const std::string& data = reference_data(),
                                  double x_max = 0.0,
                                  double near_skin = NeighborParams{}.near_skin) {
  static std::map<std::string, LammpsData> cache;
  auto it = cache.find(data);
  if (it == cache.end()) it = cache.emplace(data, read_lammps_data(data, 2)).first;
  const LammpsData& d = it->second;
  SimParams p;
  p.contact.mu = mu;
  const bool cut = x_max > 0.0;
  if (cut && (copies != 1 || x_max > d.xhi - d.xlo))
    throw std::invalid_argument("tiled_reference: x_max needs one copy and x_max <= the box width");
  const double w = cut ? x_max : d.xhi - d.xlo;
  p.scene.width = w * copies;
  for (int c = 0; c < copies; ++c)
    for (const Orifice& o : {Orifice{25.0, 4.0}, Orifice{65.0, 8.0}})
      if (o.right() < w) p.scene.orifices.push_back({o.centre + w * c, o.width});
  p.domain = {d.xlo, d.xlo + w * copies, d.ylo, d.yhi};
  p.recirculation.enabled = false;
  p.neighbor.block_w = block_w;
  p.neighbor.block_h = block_h;
  p.neighbor.skin = skin;
  p.neighbor.near_skin = near_skin;
  if (analytic_floor) {
    p.scene.floor_model = FloorModel::kAnalytic;
    // The frozen row leaves the particles at |x - c| <= D/2 out: its opening runs from the
    // last particle's edge, 0.05 d beyond the nominal edge on each side.
    for (auto& o : p.scene.orifices) o.width += 0.1;
  }
  ParticleStore s;
  s.reserve(d.atoms.size() * copies);
  const auto n = static_cast<ParticleId>(d.atoms.size());
  for (int c = 0; c < copies; ++c)
    for (auto a : d.atoms) {
      if (analytic_floor && a.frozen) continue;
      if (cut && a.x + a.radius > x_max) continue;
      a.id += n * c;
      a.x += w * c;
      s.add(a);
    }
  return Simulation(p, std::move(s));
}

}  // namespace silodem::bench
