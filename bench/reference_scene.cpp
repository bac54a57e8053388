// End-to-end benchmark on the shared LAMMPS reference scene: reads a LAMMPS data file, runs N
// steps at dt 2.5e-5 and prints ns per particle-step (particles = grains + frozen floor, as
// LAMMPS counts them) and the final state hash.
#include <omp.h>

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "lammps_io.hpp"
#include "simulation.hpp"
#include "state_hash.hpp"

int main(int argc, char** argv) {
  using namespace silodem;
  CLI::App app{"silodem end-to-end benchmark on a LAMMPS data file"};
  std::string data = std::string(SILODEM_SOURCE_DIR) + "/tests/data/settled_w40_mu0.1.data";
  long steps = 20000;
  double mu = 0.1, width = 90.0;
  int block_w = 2, block_h = 0;
  std::string floor = "particles";
  app.add_option("--data", data, "LAMMPS data file (atom_style sphere, floor = type 2)");
  app.add_option("--steps", steps, "time steps");
  app.add_option("--mu", mu, "friction");
  app.add_option("--width", width, "silo width");
  double skin = 0.2;
  app.add_option("--skin", skin, "neighbour skin (d)");
  app.add_option("--block-w", block_w, "cells per block along x");
  app.add_option("--block-h", block_h, "cells per block along y (0: full height)");
  CLI11_PARSE(app, argc, argv);

  const LammpsData d = read_lammps_data(data, 2);
  SimParams p;
  p.contact.mu = mu;
  p.scene.width = width;
  p.scene.orifices = {{25.0, 4.0}, {65.0, 8.0}};
  p.domain = {d.xlo, d.xhi, d.ylo, d.yhi};
  p.recirculation.enabled = false;
  p.neighbor.block_w = block_w;
  p.neighbor.skin = skin;
  p.neighbor.block_h = block_h;
  ParticleStore s;
  for (const auto& a : d.atoms) s.add(a);
  const double n = static_cast<double>(s.size());
  Simulation sim(p, std::move(s));
  auto cpu_seconds = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec);
  };
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  sim.setup();
  for (long k = 0; k < steps; ++k) sim.step();
  const auto t1 = std::chrono::steady_clock::now();
  const double sec = std::chrono::duration<double>(t1 - t0).count();
  const double cpu = cpu_seconds() - c0;
  std::printf("silodem threads=%d particles=%.0f steps=%ld loop_time=%.4f s ns_per_particle_step=%.3f "
              "steps_per_s=%.1f cpu_ns_per_particle_step=%.3f rebuilds=%lld pairs=%zu hash=%s\n",
              omp_get_max_threads(), n, steps, sec, sec * 1e9 / (n * static_cast<double>(steps)),
              static_cast<double>(steps) / sec, cpu * 1e9 / (n * static_cast<double>(steps)),
              static_cast<long long>(sim.rebuilds()),
              sim.list().num_pairs(), hash_hex(state_hash(sim.store(), sim.list(), sim.step_count())).c_str());
  return 0;
}
