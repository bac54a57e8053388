// Google Benchmark: load-to-load latency of a random pointer chase through buffers of 32 KiB
// to 64 MiB, one cache line per element. Where the latency steps up shows the caches this
// machine gives a thread (the VM reports none): the time step's data (about 1.5 MB on the
// reference scene) against the L2 it runs in. Headline counter: ns per load ("ns_per_load").
#include <benchmark/benchmark.h>

#include <cstddef>
#include <numeric>
#include <random>
#include <vector>

namespace {

/// One 64-byte line per element; the first word holds the next element's index.
struct alignas(64) Line {
  std::size_t next;
  char pad[64 - sizeof(std::size_t)];
};

void BM_PointerChase(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) / sizeof(Line);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
  std::vector<Line> lines(n);
  // One cycle through all lines in random order: no prefetcher can follow it.
  for (std::size_t q = 0; q < n; ++q) lines[order[q]].next = order[(q + 1) % n];
  constexpr long kLoads = 1 << 20;
  std::size_t p = order[0];
  for (std::size_t q = 0; q < n; ++q) p = lines[p].next;  // warm up
  for (auto _ : state) {
    for (long q = 0; q < kLoads; ++q) p = lines[p].next;
    benchmark::DoNotOptimize(p);
  }
  state.counters["ns_per_load"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kLoads * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_PointerChase)
    ->RangeMultiplier(2)
    ->Range(32 << 10, 64 << 20)
    ->Arg(768 << 10)
    ->Arg(1536 << 10)
    ->Arg(3 << 20);

}  // namespace

BENCHMARK_MAIN();
