#pragma once
// AVX-512 helpers shared by the pair pass and the near-list filter (only in builds with
// AVX-512F, BW and VL; SILODEM_AVX512 says whether they exist).
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__)
#define SILODEM_AVX512 1
#include <immintrin.h>

namespace silodem::avx512 {

/// base[idx[l]] for the 8 lanes, with an explicit zero source (the plain form trips g++ 12's
/// uninitialised-value check).
inline __m512d gather8(__m256i idx, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, idx, base, 8);
}

/// The lower (h = 0) or upper (h = 1) 8 of 16 indices (masked forms, for the same reason).
inline __m256i half(__m512i v, int h) {
  return h == 0 ? _mm512_maskz_extracti64x4_epi64(0xf, v, 0)
                : _mm512_maskz_extracti64x4_epi64(0xf, v, 1);
}

/// The smallest and the largest of 8 indices (halves, pairs, neighbours; g++ 12's masked
/// reductions trip its uninitialised-value check).
inline int min8(__m256i v) {
  v = _mm256_min_epi32(v, _mm256_permute2x128_si256(v, v, 1));
  v = _mm256_min_epi32(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm256_cvtsi256_si32(
      _mm256_min_epi32(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1))));
}
inline int max8(__m256i v) {
  v = _mm256_max_epi32(v, _mm256_permute2x128_si256(v, v, 1));
  v = _mm256_max_epi32(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm256_cvtsi256_si32(
      _mm256_max_epi32(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1))));
}

/// 0, 1, ..., 15.
inline __m512i lane16() {
  return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}

}  // namespace silodem::avx512
#else
#define SILODEM_AVX512 0
#endif
