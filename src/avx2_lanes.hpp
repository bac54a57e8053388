#pragma once
// AVX2 helpers shared by the pair pass and the near-list filter, for builds with AVX2 but not
// AVX-512 (Zen 3 and older, many Intel cores): 4 doubles a vector, and compaction by a
// permutation table where AVX-512 has a compress instruction. SILODEM_AVX2 says whether they
// exist.
#include "avx512_lanes.hpp"
#if !SILODEM_AVX512 && defined(__AVX2__)
#define SILODEM_AVX2 1
#include <immintrin.h>

#include <array>
#include <cstdint>

namespace silodem::avx2 {

namespace detail {

/// For each 4-bit mask, the 32-bit lanes that move the set doubles (two lanes each, when
/// `pairs`) or 32-bit values to the front, in order; the rest repeat lane 0 (never kept).
constexpr std::array<std::array<std::int32_t, 8>, 16> compress_table(bool pairs) {
  std::array<std::array<std::int32_t, 8>, 16> t{};
  for (unsigned m = 0; m < 16; ++m) {
    int o = 0;
    for (int p = 0; p < 4; ++p) {
      if (!(m & (1u << p))) continue;
      if (pairs) {
        t[m][2 * o] = 2 * p;
        t[m][2 * o + 1] = 2 * p + 1;
      } else {
        t[m][o] = p;
      }
      ++o;
    }
  }
  return t;
}

alignas(32) inline constexpr auto kCompressDoubles = compress_table(true);
alignas(32) inline constexpr auto kCompressInts = compress_table(false);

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
  const __m256i perm =
      _mm256_load_si256(reinterpret_cast<const __m256i*>(detail::kCompressInts[m].data()));
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(v), perm));
}

/// All 32-bit lanes below `left` set (a mask for the first `left` of 4 entries).
inline __m128i first_lanes(int left) {
  return _mm_cmpgt_epi32(_mm_set1_epi32(left), _mm_setr_epi32(0, 1, 2, 3));
}

/// The 32-bit lane mask widened to the 4 doubles' lanes.
inline __m256i widen(__m128i mask) { return _mm256_cvtepi32_epi64(mask); }

/// base[idx[l]] from four scalar loads: on Zen 3 these are faster than a gather instruction.
inline __m256d load4(const double* base, __m128i idx) {
  const auto lo = static_cast<unsigned long long>(_mm_cvtsi128_si64(idx));
  const auto hi = static_cast<unsigned long long>(_mm_extract_epi64(idx, 1));
  return _mm256_setr_pd(base[static_cast<std::uint32_t>(lo)], base[lo >> 32],
                        base[static_cast<std::uint32_t>(hi)], base[hi >> 32]);
}

/// Four values from the 8 consecutive ones from `first` (first[rel[l]], each rel in
/// [0, 8)): two loads and two permutes instead of four loads and inserts. The row owners of
/// a few consecutive entries are consecutive particles once rows are in storage order.
class Window8 {
 public:
  explicit Window8(__m128i rel) {
    const __m128i r2 = _mm_add_epi32(rel, rel), r2p = _mm_add_epi32(r2, _mm_set1_epi32(1));
    // A double's two 32-bit halves; the permute takes the index modulo 8, so 2 rel picks
    // within each half of the window.
    perm_ = _mm256_setr_m128i(_mm_unpacklo_epi32(r2, r2p), _mm_unpackhi_epi32(r2, r2p));
    upper_ = _mm256_castsi256_pd(widen(_mm_cmpgt_epi32(rel, _mm_set1_epi32(3))));
  }
  __m256d pick(const double* first) const {
    const auto permute = [&](__m256d v) {
      return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm_));
    };
    return _mm256_blendv_pd(permute(_mm256_loadu_pd(first)), permute(_mm256_loadu_pd(first + 4)),
                            upper_);
  }

 private:
  __m256i perm_;
  __m256d upper_;
};

/// Whether every lane of `live` has rel in [0, 8).
inline bool inside8(__m128i rel, __m128i live) {
  const __m128i in = _mm_and_si128(_mm_cmpgt_epi32(_mm_set1_epi32(8), rel),
                                   _mm_cmpgt_epi32(rel, _mm_set1_epi32(-1)));
  return _mm_testc_si128(in, live) != 0;
}

/// 0, 1, 2, 3.
inline __m128i lane4() { return _mm_setr_epi32(0, 1, 2, 3); }

}  // namespace silodem::avx2
#else
#define SILODEM_AVX2 0
#endif
