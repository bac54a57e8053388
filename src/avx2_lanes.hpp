#pragma once
// AVX2 helpers shared by the pair pass and the near-list filter, for builds with AVX2 but not
// AVX-512 (Zen 3 and older, many Intel cores): 4 doubles a vector, indexed loads by scalar
// loads, and compaction by permutation tables where AVX-512 has a compress instruction.
// SILODEM_AVX2 says whether they exist.
#include "avx512_lanes.hpp"
#if !SILODEM_AVX512 && defined(__AVX2__)
#define SILODEM_AVX2 1
#include <immintrin.h>

#include <array>
#include <cstdint>

namespace silodem::avx2 {

namespace detail {

/// For each 4-bit mask, the units (each lane is kUnits of them) that move the set lanes to the
/// front, in order; the rest repeat unit 0 (never kept).
template <class T, int kUnits>
constexpr std::array<std::array<T, 4 * kUnits>, 16> compress_units() {
  std::array<std::array<T, 4 * kUnits>, 16> t{};
  for (unsigned m = 0; m < 16; ++m) {
    int o = 0;
    for (int p = 0; p < 4; ++p) {
      if (!(m & (1u << p))) continue;
      for (int u = 0; u < kUnits; ++u) t[m][kUnits * o + u] = static_cast<T>(kUnits * p + u);
      ++o;
    }
  }
  return t;
}

// Doubles move as two 32-bit halves (vpermps); 32-bit values as four bytes (a byte shuffle
// within 128 bits, cheaper on Zen 3 than a 256-bit permute).
alignas(32) inline constexpr auto kCompressDoubles = compress_units<std::int32_t, 2>();
alignas(16) inline constexpr auto kCompressInts = compress_units<std::int8_t, 4>();

}  // namespace detail

/// The lanes of v whose bit is set in m (4 bits), moved to the front in order.
inline __m256d compress4(__m256d v, unsigned m) {
  const __m256i perm =
      _mm256_load_si256(reinterpret_cast<const __m256i*>(detail::kCompressDoubles[m].data()));
  // A permute of the bits: no arithmetic, every value (NaNs included) moves unchanged.
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm));
}

/// The same for 4 32-bit values.
inline __m128i compress4(__m128i v, unsigned m) {
  return _mm_shuffle_epi8(
      v, _mm_load_si128(reinterpret_cast<const __m128i*>(detail::kCompressInts[m].data())));
}

/// All 32-bit lanes below `left` set (a mask for the first `left` of 4 entries).
inline __m128i first_lanes(int left) {
  return _mm_cmpgt_epi32(_mm_set1_epi32(left), _mm_setr_epi32(0, 1, 2, 3));
}

/// The 32-bit lane mask widened to the 4 doubles' lanes.
inline __m256i widen(__m128i mask) { return _mm256_cvtepi32_epi64(mask); }

/// base[idx[l]] for the 4 indices at idx: four index loads and four scalar loads. On Zen 3
/// these beat a gather instruction, picks from a window by permutes, and the indices taken
/// out of a vector register (bench/RESULTS.md).
inline __m256d load4(const double* base, const std::int32_t* idx) {
  return _mm256_setr_pd(base[idx[0]], base[idx[1]], base[idx[2]], base[idx[3]]);
}

/// The same for indices in a vector (a partial group's, whose dead lanes hold 0).
inline __m256d load4(const double* base, __m128i idx) {
  const auto lo = static_cast<unsigned long long>(_mm_cvtsi128_si64(idx));
  const auto hi = static_cast<unsigned long long>(_mm_extract_epi64(idx, 1));
  return _mm256_setr_pd(base[static_cast<std::uint32_t>(lo)], base[lo >> 32],
                        base[static_cast<std::uint32_t>(hi)], base[hi >> 32]);
}

/// 0, 1, 2, 3.
inline __m128i lane4() { return _mm_setr_epi32(0, 1, 2, 3); }

}  // namespace silodem::avx2
#else
#define SILODEM_AVX2 0
#endif
