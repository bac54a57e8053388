// In-process A/B of two parameter sets on the reference scene: two simulations of it built
// side by side, advanced in alternating chunks of steps (which goes first alternates too),
// so that both see the same machine state; this VM's speed drifts by a quarter within
// minutes, which separate processes cannot share. Prints the median and quartiles of the
// per-round time ratios B/A and each side's ns per particle-step, per list entry and per
// contact. Sides that differ only in threads share one simulation instead, which the two
// take turns advancing (the same bits whatever the team).
//
//   silodem_param_ab --a "skin=0.2" --b "skin=0.1,block_w=4" [--rounds 40] [--chunk 500]
//
// Keys of a side: skin (d), near_skin (d), block_w (cells), threads, floor (particles|analytic), mu,
// x_max (cut the silo at x_max d: bench_scene.hpp), data (a settled LAMMPS data file).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "wall_clock.hpp"

namespace {

struct Side {
  double skin = 0.2, mu = 0.1, x_max = 0.0, near_skin = silodem::NeighborParams{}.near_skin;
  int block_w = 2, threads = 0;  // threads 0: OMP_NUM_THREADS
  std::string floor = "particles", data = silodem::bench::reference_data();

  /// The same simulation, whatever the threads (the bits do not depend on them).
  bool same_scene(const Side& o) const {
    return skin == o.skin && mu == o.mu && x_max == o.x_max && near_skin == o.near_skin &&
           block_w == o.block_w && floor == o.floor && data == o.data;
  }
};

double number(const std::string& name, const std::string& key, const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size())
    throw std::invalid_argument("--" + name + ": '" + key + "' needs a number, got '" + v + "'");
  return x;
}

/// Parses "key=value,key=value" (keys in the header comment).
Side parse_side(const std::string& name, const std::string& spec) {
  Side s;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("--" + name + ": '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), v = item.substr(eq + 1);
    const auto positive_int = [&] {
      const double x = number(name, key, v);
      if (x < 1 || x != static_cast<int>(x))
        throw std::invalid_argument("--" + name + ": '" + key +
                                    "' must be a positive integer, got '" + v + "'");
      return static_cast<int>(x);
    };
    if (key == "skin") s.skin = number(name, key, v);
    else if (key == "near_skin") s.near_skin = number(name, key, v);
    else if (key == "mu") s.mu = number(name, key, v);
    else if (key == "x_max") s.x_max = number(name, key, v);
    else if (key == "block_w") s.block_w = positive_int();
    else if (key == "threads") s.threads = positive_int();
    else if (key == "data") s.data = v;
    else if (key == "floor") {
      if (v != "particles" && v != "analytic")
        throw std::invalid_argument("--" + name + ": floor must be particles or analytic, got '" +
                                    v + "'");
      s.floor = v;
    } else {
      throw std::invalid_argument("--" + name + ": unknown key '" + key +
                                  "' (allowed: skin, near_skin, block_w, threads, floor, mu, x_max, data)");
    }
  }
  if (s.skin <= 0) throw std::invalid_argument("--" + name + ": skin must be > 0");
  if (!(s.near_skin >= 0 && s.near_skin <= s.skin))
    throw std::invalid_argument("--" + name + ": near_skin must be from 0 to skin");
  if (s.mu < 0) throw std::invalid_argument("--" + name + ": mu must be >= 0");
  return s;
}

double median(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace silodem;
  CLI::App app{"in-process A/B of two parameter sets on the reference scene"};
  std::string a_spec, b_spec;
  int rounds = 40, chunk = 500;
  app.add_option("--a", a_spec, "side A, key=value,...")->required();
  app.add_option("--b", b_spec, "side B, key=value,...")->required();
  app.add_option("--rounds", rounds, "alternating rounds")->check(CLI::PositiveNumber);
  app.add_option("--chunk", chunk, "steps per side and round")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  std::vector<Side> side;
  std::vector<std::optional<Simulation>> sim(2);
  try {
    side = {parse_side("a", a_spec), parse_side("b", b_spec)};
    for (int k = 0; k < (side[0].same_scene(side[1]) ? 1 : 2); ++k) {
      const Side& s = side[k];
      sim[k].emplace(bench::tiled_reference(1, s.block_w, 0, s.skin, s.floor == "analytic", s.mu,
                                            s.data, s.x_max, s.near_skin));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silodem_param_ab: %s\n", e.what());
    return 2;
  }
  const int default_threads = omp_get_max_threads();
  const auto threads = [&](int k) { return side[k].threads ? side[k].threads : default_threads; };
  // Sides that differ only in threads take turns on one simulation: the same state, data and
  // caches (two copies would each evict the other between rounds, and the two-thread side
  // suffered less from that on the paper's silo: bench/RESULTS.md 2026-12-25).
  const auto of = [&](int k) -> Simulation& { return sim[1] ? *sim[k] : *sim[0]; };
  for (int k = 0; k < (sim[1] ? 2 : 1); ++k) {
    omp_set_num_threads(threads(k));
    sim[k]->setup();
  }
  std::vector<double> ratio;
  double total[2] = {0, 0};
  for (int r = 0; r < rounds; ++r) {
    double t[2];
    for (int v = 0; v < 2; ++v) {
      const int k = v ^ (r & 1);
      omp_set_num_threads(threads(k));
      const auto t0 = std::chrono::steady_clock::now();
      // Nothing reads the state between steps, as in the reference benchmark: each step's
      // finish applies the next one's kick-drift ahead.
      of(k).advance(chunk, [] { return true; }, [](Step) { return false; });
      t[k] = seconds_since(t0);
      total[k] += t[k];
    }
    ratio.push_back(t[1] / t[0]);
  }
  const double steps = static_cast<double>(rounds) * chunk;
  std::printf("B/A median %.4f (quartiles %.4f %.4f) over %d rounds of %d steps\n",
              median(ratio, 0.5), median(ratio, 0.25), median(ratio, 0.75), rounds, chunk);
  for (int k = 0; k < 2; ++k) {
    const Simulation& s = of(k);
    const double n = static_cast<double>(s.store().size());
    const NeighborList& list = s.list();
    const double pairs = static_cast<double>(list.num_pairs());
    // Contacts: the entries that touched in the last force pass.
    double contacts = 0;
    for (std::size_t e = 0; e < list.num_pairs(); ++e) contacts += list.has_history(e) ? 1 : 0;
    // Pairs and contacts: the list at the end (they change little between builds).
    std::printf("%c: %s threads=%d particles=%.0f pairs=%.0f contacts=%.0f rebuilds=%lld "
                "ns_per_particle_step=%.3f ns_per_pair_step=%.3f ns_per_contact_step=%.3f\n",
                k ? 'B' : 'A', k ? b_spec.c_str() : a_spec.c_str(), threads(k), n, pairs,
                contacts, static_cast<long long>(s.rebuilds()), total[k] * 1e9 / (n * steps),
                total[k] * 1e9 / (pairs * steps), total[k] * 1e9 / (contacts * steps));
  }
  return 0;
}
