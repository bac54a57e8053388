// Google Benchmark micro-benchmarks, one phase of the time step (or the list rebuild) each,
// sweeping the number of particles (copies of the 7162-particle reference silo) and of
// threads. Headline counter: ns per particle and call ("ns_per_particle").
#include <benchmark/benchmark.h>
#include <omp.h>

#include <map>
#include <memory>
#include <numeric>

#include "bench_scene.hpp"
#include "integrator.hpp"
#include "pair_forces.hpp"

namespace silodem {
namespace {

/// A fresh copy of a warmed-up tiled scene (a few steps, so histories and lists are
/// realistic); a copy per benchmark, so one phase's repeated calls cannot disturb another's.
Simulation& scene(int copies) {
  static std::map<int, Simulation> warm;
  static std::unique_ptr<Simulation> current;
  auto it = warm.find(copies);
  if (it == warm.end()) {
    it = warm.emplace(copies, bench::tiled_reference(copies)).first;
    it->second.setup();
    for (int k = 0; k < 50; ++k) it->second.step();
  }
  current = std::make_unique<Simulation>(it->second);
  return *current;
}

void per_particle(benchmark::State& state, const Simulation& sim) {
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(sim.store().size()) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["particles"] = static_cast<double>(sim.store().size());
  state.counters["threads"] = omp_get_max_threads();
}

void set_threads(const benchmark::State& state) { omp_set_num_threads(static_cast<int>(state.range(1))); }

void BM_PairForces(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
#pragma omp parallel
    accumulate_pair_forces(sim.mutable_store(), sim.list(), sim.params().contact, true);
  }
  per_particle(state, sim);
}

void BM_ListBuild(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  CellSort cells;
  cells.build(sim.grid(), sim.store().x, sim.store().y);
  NeighborList fresh;
  std::vector<Index> identity(sim.store().size());
  std::iota(identity.begin(), identity.end(), Index{0});
  for (auto _ : state) {
    fresh.build(sim.grid(), cells, sim.store(), sim.params().neighbor.skin, sim.list(), identity);
    benchmark::DoNotOptimize(fresh.partner.data());
  }
  per_particle(state, sim);
}

void BM_CellSort(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  CellSort cells;
  for (auto _ : state) {
    cells.build(sim.grid(), sim.store().x, sim.store().y);
    benchmark::DoNotOptimize(cells.order.data());
  }
  per_particle(state, sim);
}

void BM_Reorder(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  ParticleStore copy = sim.store();
  std::vector<Index> perm(copy.size());
  std::iota(perm.begin(), perm.end(), Index{0});
  for (auto _ : state) {
    copy.reorder(perm, true);
    benchmark::DoNotOptimize(copy.x.data());
  }
  per_particle(state, sim);
}

/// The whole list rebuild between steps: cell sort, reorder, Verlet list with the history
/// carried over, near-list filter, wall candidates (Simulation::rebuild).
void BM_Rebuild(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sim.rebuild();
    benchmark::DoNotOptimize(sim.list().partner.data());
  }
  per_particle(state, sim);
}

void BM_Integrate(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  ParticleStore copy = sim.store();
  const auto& p = sim.params();
  for (auto _ : state) {
    // dt = 0 keeps the state fixed; the work is that of a real step's two passes.
    benchmark::DoNotOptimize(kick_drift(copy, 0.0, p.scene.g, WatchLines{p.scene.floor_y, p.domain.y_lo - 2.0}, true));
  }
  per_particle(state, sim);
}

void BM_Walls(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  ParticleStore copy = sim.store();
  for (auto _ : state) {
#pragma omp parallel
    flat_wall_forces(copy, sim.params().scene, sim.params().contact, sim.wall_candidates(),
                     sim.floor_candidates(), true);
  }
  per_particle(state, sim);
}

void BM_WholeStep(benchmark::State& state) {
  set_threads(state);
  Simulation& sim = scene(static_cast<int>(state.range(0)));
  for (auto _ : state) sim.step();
  per_particle(state, sim);
}

void sweep(benchmark::internal::Benchmark* b) {
  for (int copies : {1, 4, 16})
    for (int threads : {1, 2}) b->Args({copies, threads});
  b->ArgNames({"copies", "threads"})->UseRealTime();
}

BENCHMARK(BM_PairForces)->Apply(sweep);
BENCHMARK(BM_ListBuild)->Apply(sweep);
BENCHMARK(BM_CellSort)->Apply(sweep);
BENCHMARK(BM_Reorder)->Apply(sweep);
BENCHMARK(BM_Rebuild)->Apply(sweep);
BENCHMARK(BM_Integrate)->Apply(sweep);
BENCHMARK(BM_Walls)->Apply(sweep);
BENCHMARK(BM_WholeStep)->Apply(sweep);

}  // namespace
}  // namespace silodem

BENCHMARK_MAIN();
