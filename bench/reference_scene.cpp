// End-to-end benchmark on the shared LAMMPS reference scene: reads the LAMMPS data file (or
// tiles `--copies` of it side by side), runs N steps at dt 2.5e-5 and prints ns per
// particle-step (particles = grains + frozen floor, as LAMMPS counts them), memory per
// particle and the final state hash; --sweep-log writes the multi-thread sweeps step by step.
#include <omp.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "huge_page_heap.hpp"
#include "state_hash.hpp"
#include "thread_blocks.hpp"

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec);
}

/// Mean wall time of one event in microseconds (0 when there was none).
double per_event_us(double seconds, std::int64_t events) {
  return events > 0 ? seconds * 1e6 / static_cast<double>(events) : 0.0;
}

/// Bytes held by the store, the near list and the Verlet list (capacities), per particle.
double bytes_per_particle(const silodem::Simulation& sim) {
  return static_cast<double>(sim.store().bytes() + sim.list().bytes() +
                             sim.candidates().bytes()) /
         static_cast<double>(sim.store().size());
}

/// Which list entries touch at the store's positions (the force pass's test).
std::vector<std::uint8_t> touching_entries(const silodem::Simulation& sim) {
  std::vector<std::uint8_t> t(sim.list().num_pairs());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = sim.list().touches(k, sim.store());
  return t;
}

/// How much the set of touching list entries changes from one step to the next: entries
/// that start or stop touching, and the fraction of the pair pass's batches (512 entries of
/// a block) and of 16-entry groups with at least one. Steps with a list rebuild are not
/// compared.
class TouchChurn {
 public:
  void observe(const silodem::Simulation& sim) {
    std::vector<std::uint8_t> now = touching_entries(sim);
    if (sim.rebuilds() == rebuilds_ && now.size() == last_.size()) compare(sim.list(), now);
    rebuilds_ = sim.rebuilds();
    last_ = std::move(now);
  }
  void print() const {
    const auto frac = [](long a, long b) { return b ? static_cast<double>(a) / b : 0.0; };
    std::printf("touch_churn compared_steps=%ld flips_per_step=%.1f changed_batches512=%.3f "
                "changed_groups16=%.4f\n",
                steps_, frac(flips_, steps_), frac(changed_[0], units_[0]),
                frac(changed_[1], units_[1]));
  }

 private:
  void compare(const silodem::NeighborList& list, const std::vector<std::uint8_t>& now) {
    ++steps_;
    const std::size_t nblocks = list.block_row_begin.size() - 1;
    for (std::size_t b = 0; b < nblocks; ++b) {
      const long k0 = list.row_begin[list.block_row_begin[b]];
      const long k1 = list.row_begin[list.block_row_begin[b + 1]];
      const long width[2] = {512, 16};
      for (int u = 0; u < 2; ++u)
        for (long k = k0; k < k1; k += width[u]) {
          long flips = 0;
          for (long e = k; e < std::min(k + width[u], k1); ++e) flips += now[e] != last_[e];
          ++units_[u];
          changed_[u] += flips > 0;
          if (u == 0) flips_ += flips;
        }
    }
  }
  long long rebuilds_ = -1;
  std::vector<std::uint8_t> last_;
  long steps_ = 0, flips_ = 0, units_[2] = {0, 0}, changed_[2] = {0, 0};
};

/// One row of the sweep log (--sweep-log): the step, the sweep's direction, then each
/// thread's share of the work and sweep time in us, and the first block of each thread's run
/// after the first (where the runs meet); the header first.
void log_sweep(std::FILE* f, const silodem::Simulation& sim, bool header) {
  const auto& shares = sim.thread_balance().last_shares();
  const auto& seconds = sim.thread_balance().last_seconds();
  if (header) {
    std::fprintf(f, "step,direction");
    for (std::size_t t = 0; t < shares.size(); ++t) std::fprintf(f, ",share_%zu", t);
    for (std::size_t t = 0; t < seconds.size(); ++t) std::fprintf(f, ",sweep_us_%zu", t);
    for (std::size_t t = 1; t < shares.size(); ++t) std::fprintf(f, ",first_block_%zu", t);
    std::fprintf(f, "\n");
  }
  std::fprintf(f, "%lld,%s", static_cast<long long>(sim.step_count()),
               sim.last_sweep_down() ? "down" : "up");
  for (double v : shares) std::fprintf(f, ",%.6f", v);
  for (double v : seconds) std::fprintf(f, ",%.3f", v * 1e6);
  const int nt = static_cast<int>(shares.size());
  for (int t = 1; t < nt; ++t)
    std::fprintf(f, ",%d", silodem::thread_block_run(sim.list(), t, nt, shares).first);
  std::fprintf(f, "\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace silodem;
  // As the silodem program runs (compare_lammps.sh gives LAMMPS the same heap).
  reexec_with_huge_page_heap(argv);
  CLI::App app{"silodem end-to-end benchmark on the LAMMPS reference scene"};
  long steps = 20000;
  int copies = 1, block_w = 2, block_h = 0;
  double skin = 0.2;
  app.add_option("--steps", steps, "time steps");
  app.add_option("--copies", copies, "reference silos side by side (1: the LAMMPS scene; more loosen where they meet, bench_scene.hpp)");
  app.add_option("--skin", skin, "neighbour skin (d)");
  double near_skin = NeighborParams{}.near_skin;
  app.add_option("--near-skin", near_skin,
                 "near skin (d): the pair pass tests the entries this close to touching (0: all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--block-w", block_w, "cells per block along x");
  app.add_option("--block-h", block_h, "cells per block along y (0: full height)");
  std::string floor = "particles";
  app.add_option("--floor", floor, "floor model: particles (the paper's) or analytic")
      ->check(CLI::IsMember({"particles", "analytic"}));
  std::string data = bench::reference_data();
  app.add_option("--data", data,
                 "settled LAMMPS data file with the reference orifice layout (default: the "
                 "shared reference scene)")
      ->check(CLI::ExistingFile);
  double mu = 0.1;
  app.add_option("--mu", mu, "friction coefficient (0: frictionless, no tangential law)")
      ->check(CLI::NonNegativeNumber);
  long chunk = 100;
  app.add_option("--chunk", chunk,
                 "steps per timed chunk: also prints the fastest chunk's ns per particle-step, "
                 "which contention from other guests on the host disturbs least (inf if the run is "
                 "shorter than one chunk)")
      ->check(CLI::PositiveNumber);
  bool block_work = false;
  app.add_flag("--block-work", block_work,
               "also print each block's work estimate at the end (entries + 3 per contact at "
               "the last list build or filter): where a scene is dense or loose");
  bool churn = false;
  app.add_flag("--touch-churn", churn,
               "also count how the touching list entries change from step to step (slower)");
  std::string sweep_log;
  app.add_option("--sweep-log", sweep_log,
                 "CSV file for every multi-thread fused step: its direction and each thread's "
                 "share of the work and sweep time (us); empty on one thread");
  CLI11_PARSE(app, argc, argv);
  std::FILE* sweeps = nullptr;
  if (!sweep_log.empty() && !(sweeps = std::fopen(sweep_log.c_str(), "w"))) {
    std::fprintf(stderr, "--sweep-log: cannot write '%s'\n", sweep_log.c_str());
    return 2;
  }

  Simulation sim =
      bench::tiled_reference(copies, block_w, block_h, skin, floor == "analytic", mu, data, 0.0,
                             near_skin);
  const double n = static_cast<double>(sim.store().size());
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  sim.setup();
  // The setup's build touches every array for the first time: the steps' rebuilds apart.
  const std::int64_t setup_rebuilds = sim.rebuilds();
  const double setup_rebuild_seconds = sim.rebuild_seconds();
  TouchChurn touch_churn;
  // The fastest chunk of `chunk` steps (timed between steps; the first starts after setup).
  double best_chunk = std::numeric_limits<double>::infinity();
  long in_chunk = 0;
  auto chunk_start = std::chrono::steady_clock::now();
  // As a run does (RunDriver): fused steps in one parallel region, the others one by one.
  // A row whenever the balance has counted another sweep (once per multi-thread fused step).
  long counted = 0;
  bool header = true;
  const auto between = [&] {
    if (churn) touch_churn.observe(sim);
    if (sweeps && sim.thread_balance().timing().steps() != counted) {
      counted = sim.thread_balance().timing().steps();
      log_sweep(sweeps, sim, header);
      header = false;
    }
    if (++in_chunk == chunk) {
      const auto now = std::chrono::steady_clock::now();
      best_chunk = std::min(best_chunk, std::chrono::duration<double>(now - chunk_start).count());
      chunk_start = now;
      in_chunk = 0;
    }
    return true;
  };
  // Nothing reads the state between steps (the churn counter does): each step's finish
  // applies the next one's kick-drift ahead, as in a run with no observer due.
  sim.advance(steps, between, [&](Step) { return churn; });
  const auto t1 = std::chrono::steady_clock::now();
  const double sec = std::chrono::duration<double>(t1 - t0).count();
  const double cpu = cpu_seconds() - c0;
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  std::printf(
      "silodem floor=%s mu=%g threads=%d particles=%.0f steps=%ld loop_time=%.4f s "
      "ns_per_particle_step=%.3f best_chunk_ns_per_particle_step=%.3f "
      "steps_per_s=%.1f cpu_ns_per_particle_step=%.3f bytes_per_particle=%.1f "
      "max_rss_bytes_per_particle=%.1f rebuilds=%lld rebuild_us_each_after_setup=%.1f refilters=%lld "
      "refilter_us_each=%.1f fused_steps=%lld "
      "drifts_ahead=%lld pairs=%zu near_pairs=%zu hash=%s\n",
      floor.c_str(), mu, omp_get_max_threads(), n, steps, sec,
      sec * 1e9 / (n * static_cast<double>(steps)),
      best_chunk * 1e9 / (n * static_cast<double>(chunk)), static_cast<double>(steps) / sec,
      cpu * 1e9 / (n * static_cast<double>(steps)), bytes_per_particle(sim),
      static_cast<double>(u.ru_maxrss) * 1024.0 / n, static_cast<long long>(sim.rebuilds()),
      per_event_us(sim.rebuild_seconds() - setup_rebuild_seconds, sim.rebuilds() - setup_rebuilds),
      static_cast<long long>(sim.refilters()), per_event_us(sim.refilter_seconds(), sim.refilters()),
      static_cast<long long>(sim.fused_steps()),
      static_cast<long long>(sim.drifts_ahead()),
      sim.candidates().num_pairs(), sim.list().num_pairs(),
      hash_hex(state_hash(sim.store(), sim.list(), sim.step_count())).c_str());
  // How the fused sweep split the work between the threads at the end (thread_balance.hpp).
  std::printf("thread_shares=");
  for (std::size_t t = 0; t < sim.thread_shares().size(); ++t)
    std::printf("%s%.3f", t ? "," : "", sim.thread_shares()[t]);
  std::printf("\n");
  // The sweeps' times per thread and their mean spread per step, the faster threads' wait.
  const SweepTiming& st = sim.thread_balance().timing();
  if (st.threads() > 1) {
    std::printf("sweep_steps=%ld sweep_us=", st.steps());
    for (int t = 0; t < st.threads(); ++t) std::printf("%s%.2f", t ? "," : "", st.mean(t) * 1e6);
    std::printf(" sweep_sd_us=");
    for (int t = 0; t < st.threads(); ++t) std::printf("%s%.2f", t ? "," : "", st.sd(t) * 1e6);
    std::printf(" sweep_spread_us=%.2f spread_over_longest=%.3f\n", st.mean_spread() * 1e6,
                st.mean_longest() > 0.0 ? st.mean_spread() / st.mean_longest() : 0.0);
  }
  if (block_work) {
    const std::vector<long>& w = sim.list().block_work;
    std::printf("block_work=");
    for (std::size_t b = 0; b < w.size(); ++b) std::printf("%s%ld", b ? "," : "", w[b]);
    std::printf("\n");
  }
  if (churn) touch_churn.print();
  if (sweeps && std::fclose(sweeps) != 0) {
    std::fprintf(stderr, "--sweep-log: writing '%s' failed\n", sweep_log.c_str());
    return 1;
  }
  return 0;
}
