// How far one core's upward stream over an array reaches into the lines after it, which
// another core writes: the hardware prefetcher runs ahead of the stream and takes copies of
// those lines, which the writer then has to claim back. That is the fused step's seam: the
// run below streams over its last block while the run above writes its first block, the
// next one in storage, in every step (bench/RESULTS.md, 2026-12-23). Two threads pinned to
// two CPUs take turns: the owner writes its `tail` doubles, then the streamer reads and
// writes `head` doubles that end `gap` bytes before the owner's first one. Prints the
// owner's write time (median over the turns, until its stores have their lines) with the
// boundary on a 4 KB page boundary and in the middle of a page, with the streamer idle, and
// for gaps from 0 to 32 KB: where the time falls to the idle one, the stream no longer
// reaches the owner's lines.
//
//   silodem_prefetch_spill_bench [--cpus "0 1"] [--rounds N] [--head D] [--tail D]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "two_cpus.hpp"

namespace {

using silodem::bench::Flag, silodem::bench::pin_to, silodem::bench::relax;

/// Median over `rounds` of the owner's time (ns) to write its `tail` doubles at `boundary`
/// after the streamer, on the other CPU, has streamed over the `head` doubles that end `gap`
/// doubles before it (or, with `stream` false, has only taken its turn).
double owner_write_ns(double* data, long boundary, long head, long tail, int rounds, bool stream,
                      const std::vector<int>& cpus, long gap = 0) {
  Flag turn;  // even: the owner's turn, odd: the streamer's
  std::vector<double> times;
  std::thread streamer([&] {
    pin_to(cpus[1]);
    for (int r = 0; r < rounds; ++r) {
      while (turn.value.load(std::memory_order_acquire) != 2 * r + 1) relax();
      if (stream)
        for (long i = boundary - gap - head; i < boundary - gap; ++i) data[i] = data[i] * 0.5 + 1.0;
      turn.value.store(2 * r + 2, std::memory_order_release);
    }
  });
  pin_to(cpus[0]);
  for (int r = 0; r < rounds; ++r) {
    while (turn.value.load(std::memory_order_acquire) != 2 * r) relax();
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = boundary; i < boundary + tail; ++i) data[i] += 1.0;
    // Until the stores have their lines, not only until they retire.
    std::atomic_thread_fence(std::memory_order_seq_cst);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    turn.value.store(2 * r + 1, std::memory_order_release);
  }
  streamer.join();
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"prefetcher spill from one core's stream into the next core's lines"};
  std::vector<int> cpus{0, 1};
  int rounds = 20001;
  long head = 2048, tail = 256;
  app.add_option("--cpus", cpus, "the owner's and the streamer's CPU")->expected(2);
  app.add_option("--rounds", rounds, "turns of each (the median is printed)")
      ->check(CLI::PositiveNumber);
  app.add_option("--head", head, "doubles the streamer reads and writes")
      ->check(CLI::PositiveNumber);
  app.add_option("--tail", tail, "doubles the owner writes")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  for (int cpu : cpus)
    if (!pin_to(cpu)) {
      std::fprintf(stderr,
                   "prefetch_spill_bench: --cpus: CPU %d is not available to this process\n", cpu);
      return 2;
    }

  constexpr long kPage = 4096 / sizeof(double);
  const long max_gap = 4096 + kPage;  // doubles: the largest gap below, and a page
  // Whole pages: aligned_alloc takes a size that is a multiple of the alignment.
  const long span = ((head + max_gap + tail) / kPage + 4) * kPage;
  auto* data = static_cast<double*>(std::aligned_alloc(4096, span * sizeof(double)));
  if (data == nullptr) {
    std::fprintf(stderr, "prefetch_spill_bench: cannot allocate %ld doubles\n", span);
    return 1;
  }
  std::fill(data, data + span, 1.0);
  const long aligned = (head / kPage + 1) * kPage + max_gap;  // on a page boundary
  const long mid = aligned + kPage / 2;                       // half a page on
  const double on_page = owner_write_ns(data, aligned, head, tail, rounds, true, cpus);
  const double mid_page = owner_write_ns(data, mid, head, tail, rounds, true, cpus);
  const double idle = owner_write_ns(data, aligned, head, tail, rounds, false, cpus);
  std::printf(
      "owner_write_ns boundary_on_page=%.0f boundary_mid_page=%.0f streamer_idle=%.0f "
      "(median of %d turns; owner writes %ld doubles after the streamer's %ld; cpus=%d,%d)\n",
      on_page, mid_page, idle, rounds, tail, head, cpus[0], cpus[1]);
  // The streamer's end that far below the owner's first line: how far the spill reaches.
  std::printf("owner_write_ns by gap (bytes) between the streamer's end and the owner's start:");
  for (long gap : {0L, 8L, 32L, 64L, 128L, 256L, 512L, 1024L, 2048L, 4096L})
    std::printf(" %ld:%.0f", gap * 8,
                owner_write_ns(data, mid, head, tail, rounds, true, cpus, gap));
  std::printf("\n");
  std::free(data);
  return 0;
}
