// Round trip of a cache line between two cores: two threads pinned to CPUs A and B hand a
// counter back and forth through two atomics on their own lines. The fused step's threads
// meet a few times per step (marks, the end-of-step gather), and the run-boundary blocks'
// data cross between them, so the 2-thread step slows when this rises: on the benchmark VM
// it has read about 100 ns at times and about 500 ns at others (the host places the vCPUs),
// switching within minutes, while one thread's speed stays the same (bench/RESULTS.md). Prints the
// median of the batches' mean round trips; bench/compare_lammps.sh prints it before and after its
// runs and before each repeat.
//
//   silodem_core_latency_bench [--cpus "0 1"] [--trips N] [--batches B]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "two_cpus.hpp"

using silodem::bench::Flag, silodem::bench::pin_to, silodem::bench::relax;

int main(int argc, char** argv) {
  CLI::App app{"round trip of a cache line between two CPUs"};
  std::vector<int> cpus{0, 1};
  long trips = 100000;
  int batches = 9;
  app.add_option("--cpus", cpus, "the two CPUs")->expected(2);
  app.add_option("--trips", trips, "round trips per batch")->check(CLI::PositiveNumber);
  app.add_option("--batches", batches, "batches (the median is printed)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  Flag ping, pong;
  std::atomic<bool> pinned_ok{true};
  std::thread echo([&] {
    if (!pin_to(cpus[1])) pinned_ok = false;
    for (long i = 1; i <= trips * batches; ++i) {
      while (ping.value.load(std::memory_order_acquire) != i) relax();
      pong.value.store(i, std::memory_order_release);
    }
  });
  if (!pin_to(cpus[0])) pinned_ok = false;
  std::vector<double> ns;
  long i = 0;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < trips; ++k) {
      ++i;
      ping.value.store(i, std::memory_order_release);
      while (pong.value.load(std::memory_order_acquire) != i) relax();
    }
    const auto t1 = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                 static_cast<double>(trips));
  }
  echo.join();
  if (!pinned_ok) {
    std::fprintf(stderr, "silodem_core_latency_bench: cannot pin to CPUs %d and %d\n", cpus[0],
                 cpus[1]);
    return 2;
  }
  std::sort(ns.begin(), ns.end());
  std::printf(
      "core_round_trip_ns=%.0f cpus=%d,%d (median of %d batches of %ld; min %.0f, max %.0f)\n",
      ns[ns.size() / 2], cpus[0], cpus[1], batches, trips, ns.front(), ns.back());
  return 0;
}
