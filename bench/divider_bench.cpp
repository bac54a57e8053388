// Google Benchmark: the throughput of the force law's slowest operations on this CPU, square
// roots and divisions of doubles, 4 (AVX) or 2 (SSE) to an instruction, in 4 independent
// chains so that the unit's throughput, not its latency, sets the time. The law does two of
// each per contact. Headline counter: ns per instruction ("ns_per_op").
#include <benchmark/benchmark.h>
#include <immintrin.h>

namespace {

constexpr long kOps = 1 << 20;

void per_op(benchmark::State& state) {
  state.counters["ns_per_op"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kOps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

#if defined(__AVX__)
/// Four chains a = sqrt(a + c): the add keeps the values from converging to a fixed point
/// the hardware might shortcut, and costs far less than the square root.
void BM_SqrtPd256(benchmark::State& state) {
  const __m256d c = _mm256_set1_pd(1.7);
  for (auto _ : state) {
    __m256d a = _mm256_set1_pd(2.0), b = _mm256_set1_pd(3.0), d = _mm256_set1_pd(5.0),
            e = _mm256_set1_pd(7.0);
    for (long i = 0; i < kOps; i += 4) {
      a = _mm256_sqrt_pd(_mm256_add_pd(a, c));
      b = _mm256_sqrt_pd(_mm256_add_pd(b, c));
      d = _mm256_sqrt_pd(_mm256_add_pd(d, c));
      e = _mm256_sqrt_pd(_mm256_add_pd(e, c));
    }
    benchmark::DoNotOptimize(_mm256_add_pd(_mm256_add_pd(a, b), _mm256_add_pd(d, e)));
  }
  per_op(state);
}
BENCHMARK(BM_SqrtPd256);

/// Four chains a = c / a, c close to 1 so the values stay normal.
void BM_DivPd256(benchmark::State& state) {
  const __m256d c = _mm256_set1_pd(1.0000001);
  for (auto _ : state) {
    __m256d a = _mm256_set1_pd(2.0), b = _mm256_set1_pd(3.0), d = _mm256_set1_pd(5.0),
            e = _mm256_set1_pd(7.0);
    for (long i = 0; i < kOps; i += 4) {
      a = _mm256_div_pd(c, a);
      b = _mm256_div_pd(c, b);
      d = _mm256_div_pd(c, d);
      e = _mm256_div_pd(c, e);
    }
    benchmark::DoNotOptimize(_mm256_add_pd(_mm256_add_pd(a, b), _mm256_add_pd(d, e)));
  }
  per_op(state);
}
BENCHMARK(BM_DivPd256);
#endif

/// The square root of 2 doubles (SSE2): on Zen 3 it costs as much as that of 4.
void BM_SqrtPd128(benchmark::State& state) {
  const __m128d c = _mm_set1_pd(1.7);
  for (auto _ : state) {
    __m128d a = _mm_set1_pd(2.0), b = _mm_set1_pd(3.0), d = _mm_set1_pd(5.0),
            e = _mm_set1_pd(7.0);
    for (long i = 0; i < kOps; i += 4) {
      a = _mm_sqrt_pd(_mm_add_pd(a, c));
      b = _mm_sqrt_pd(_mm_add_pd(b, c));
      d = _mm_sqrt_pd(_mm_add_pd(d, c));
      e = _mm_sqrt_pd(_mm_add_pd(e, c));
    }
    benchmark::DoNotOptimize(_mm_add_pd(_mm_add_pd(a, b), _mm_add_pd(d, e)));
  }
  per_op(state);
}
BENCHMARK(BM_SqrtPd128);

}  // namespace

BENCHMARK_MAIN();
