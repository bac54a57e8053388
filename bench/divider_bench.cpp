// Google Benchmark: the throughput of the force law's slowest operations on this CPU, square
// roots and divisions of doubles, 4 (AVX) or 2 (SSE) to an instruction, in 4 independent
// chains so that the unit's throughput, not its latency, sets the time. The law does two of
// each per contact. Headline counter: ns per instruction ("ns_per_op").
#include <benchmark/benchmark.h>
#include <immintrin.h>

namespace {

constexpr long kOps = 1 << 20;

/// kOps instructions as 4 chains v = step(v) from 2, 3, 5 and 7 (set(x) makes a vector).
template <class Set, class Step, class Add>
void chains(benchmark::State& state, Set set, Step step, Add add) {
  for (auto _ : state) {
    auto a = set(2.0), b = set(3.0), c = set(5.0), d = set(7.0);
    for (long i = 0; i < kOps; i += 4) {
      a = step(a);
      b = step(b);
      c = step(c);
      d = step(d);
    }
    benchmark::DoNotOptimize(add(add(a, b), add(c, d)));
  }
  state.counters["ns_per_op"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kOps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

#if defined(__AVX__)
const auto set256 = [](double x) { return _mm256_set1_pd(x); };
const auto add256 = [](__m256d a, __m256d b) { return _mm256_add_pd(a, b); };

/// v = sqrt(v + 1.7): the add keeps the values from a fixed point the hardware might
/// shortcut, and costs far less than the square root.
void BM_SqrtPd256(benchmark::State& state) {
  const __m256d c = _mm256_set1_pd(1.7);
  chains(state, set256, [c](__m256d v) { return _mm256_sqrt_pd(_mm256_add_pd(v, c)); }, add256);
}
BENCHMARK(BM_SqrtPd256);

/// v = c / v, c close to 1 so the values stay normal.
void BM_DivPd256(benchmark::State& state) {
  const __m256d c = _mm256_set1_pd(1.0000001);
  chains(state, set256, [c](__m256d v) { return _mm256_div_pd(c, v); }, add256);
}
BENCHMARK(BM_DivPd256);
#endif

/// The square root of 2 doubles (SSE2): on Zen 3 it costs as much as that of 4.
void BM_SqrtPd128(benchmark::State& state) {
  const __m128d c = _mm_set1_pd(1.7);
  chains(
      state, [](double x) { return _mm_set1_pd(x); },
      [c](__m128d v) { return _mm_sqrt_pd(_mm_add_pd(v, c)); },
      [](__m128d a, __m128d b) { return _mm_add_pd(a, b); });
}
BENCHMARK(BM_SqrtPd128);

}  // namespace

BENCHMARK_MAIN();
