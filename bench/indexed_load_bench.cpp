// Google Benchmark: the cost of fetching per-particle values by index, 8 lanes at a time, as
// the pair kernel does for each listed pair. Compares AVX-512 gathers from separate arrays
// (the structure-of-arrays store) with one load per particle from interleaved records, for
// 2 values (x, y) and 3 values (vx, vy, omega). Indices are random over 8192 particles, so
// the data (64 to 256 KiB) sit in L2, as a block's particles do during its pair pass.
// Headline counter: ns per group of 8 indices ("ns_per_group").
#include <benchmark/benchmark.h>
#include <immintrin.h>

#include <cstdint>
#include <random>
#include <vector>

// Masked forms of the shuffles throughout: the plain ones trip g++ 12's uninitialised check.

namespace {

#if defined(__AVX512F__)
constexpr int kParticles = 8192;
constexpr int kIndices = 1 << 16;

std::vector<std::int32_t> random_indices() {
  std::mt19937 g(12345);
  std::vector<std::int32_t> idx(kIndices);
  for (auto& v : idx) v = static_cast<std::int32_t>(g() % kParticles);
  return idx;
}

void per_group(benchmark::State& state) {
  state.counters["ns_per_group"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * (kIndices / 8) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

/// Fields separate arrays of kParticles each; one gather per field and group.
void BM_Gather(benchmark::State& state) {
  const int fields = static_cast<int>(state.range(0));
  const std::vector<std::int32_t> idx = random_indices();
  std::vector<double> soa(static_cast<std::size_t>(fields) * kParticles, 1.0);
  for (auto _ : state) {
    __m512d acc = _mm512_setzero_pd();
    // An explicit zero source: the plain gather trips g++ 12's uninitialised check.
    const __m512d zero = _mm512_setzero_pd();
    for (int k = 0; k < kIndices; k += 8) {
      const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&idx[k]));
      for (int f = 0; f < fields; ++f)
        acc = _mm512_add_pd(acc, _mm512_mask_i32gather_pd(zero, 0xff, i, soa.data() + f * kParticles, 8));
    }
    benchmark::DoNotOptimize(acc);
  }
  per_group(state);
}
BENCHMARK(BM_Gather)->ArgName("fields")->Arg(2)->Arg(3);

/// (x, y) records of 16 bytes: 8 loads and 6 shuffles give both fields of a group.
void BM_InterleavedPairs(benchmark::State& state) {
  const std::vector<std::int32_t> idx = random_indices();
  std::vector<double> aos(2 * kParticles, 1.0);
  const double* b = aos.data();
  for (auto _ : state) {
    __m512d acc = _mm512_setzero_pd();
    for (int k = 0; k < kIndices; k += 8) {
      const std::int32_t* id = &idx[k];
      const auto two = [&](int l, int m) {
        return _mm256_insertf128_pd(_mm256_zextpd128_pd256(_mm_loadu_pd(b + 2 * id[l])),
                                    _mm_loadu_pd(b + 2 * id[m]), 1);
      };
      const __m512d even = _mm512_maskz_insertf64x4(0xff, _mm512_maskz_broadcast_f64x4(0x0f, two(0, 2)), two(4, 6), 1);
      const __m512d odd = _mm512_maskz_insertf64x4(0xff, _mm512_maskz_broadcast_f64x4(0x0f, two(1, 3)), two(5, 7), 1);
      acc = _mm512_add_pd(acc, _mm512_add_pd(_mm512_maskz_unpacklo_pd(0xff, even, odd),
                                             _mm512_maskz_unpackhi_pd(0xff, even, odd)));
    }
    benchmark::DoNotOptimize(acc);
  }
  per_group(state);
}
BENCHMARK(BM_InterleavedPairs);

/// (vx, vy, omega, pad) records of 32 bytes: 8 loads and 11 shuffles give three fields.
void BM_InterleavedQuads(benchmark::State& state) {
  const std::vector<std::int32_t> idx = random_indices();
  std::vector<double> aos(4 * kParticles, 1.0);
  const double* b = aos.data();
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  for (auto _ : state) {
    __m512d acc = _mm512_setzero_pd();
    for (int k = 0; k < kIndices; k += 8) {
      const std::int32_t* id = &idx[k];
      const auto two = [&](int l, int m) {
        return _mm512_maskz_insertf64x4(0xff, _mm512_maskz_broadcast_f64x4(0x0f, _mm256_loadu_pd(b + 4 * id[l])),
                                  _mm256_loadu_pd(b + 4 * id[m]), 1);
      };
      const __m512d z0 = two(0, 4), z1 = two(1, 5), z2 = two(2, 6), z3 = two(3, 7);
      const __m512d t0 = _mm512_maskz_unpacklo_pd(0xff, z0, z1), t1 = _mm512_maskz_unpackhi_pd(0xff, z0, z1);
      const __m512d t2 = _mm512_maskz_unpacklo_pd(0xff, z2, z3), t3 = _mm512_maskz_unpackhi_pd(0xff, z2, z3);
      const __m512d vx = _mm512_maskz_permutex2var_pd(0xff, t0, first, t2);
      const __m512d vy = _mm512_maskz_permutex2var_pd(0xff, t1, first, t3);
      const __m512d w = _mm512_maskz_permutex2var_pd(0xff, t0, second, t2);
      acc = _mm512_add_pd(acc, _mm512_add_pd(vx, _mm512_add_pd(vy, w)));
    }
    benchmark::DoNotOptimize(acc);
  }
  per_group(state);
}
BENCHMARK(BM_InterleavedQuads);
#endif

}  // namespace

BENCHMARK_MAIN();
