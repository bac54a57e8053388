// The AVX2 helpers of the pair pass, against scalar references: every compaction mask, and
// the indexed loads at every index. Bit equality (the pair pass's contract), so NaNs and
// signed zeros are among the values.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "avx2_lanes.hpp"

namespace {

#if SILODEM_AVX2
using namespace silodem;

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

TEST(Avx2Lanes, CompressMovesTheSetLanesToTheFrontInOrder) {
  const double in[4] = {-0.0, std::numeric_limits<double>::quiet_NaN(), 1.5, -2.25e-300};
  const std::int32_t ints[4] = {7, -3, 1 << 30, 0};
  for (unsigned m = 0; m < 16; ++m) {
    alignas(32) double out[4];
    alignas(16) std::int32_t iout[4];
    _mm256_store_pd(out, avx2::compress4(_mm256_loadu_pd(in), m));
    _mm_store_si128(reinterpret_cast<__m128i*>(iout),
                    avx2::compress4(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ints)), m));
    int o = 0;
    for (int l = 0; l < 4; ++l) {
      if (!(m & (1u << l))) continue;
      EXPECT_EQ(bits(out[o]), bits(in[l])) << "mask " << m << " lane " << l;
      EXPECT_EQ(iout[o], ints[l]) << "mask " << m << " lane " << l;
      ++o;
    }
  }
}

TEST(Avx2Lanes, LoadsFromIndicesInMemoryOrInAVectorMatchScalarLoads) {
  std::vector<double> a(16);
  for (int q = 0; q < 16; ++q) a[q] = q % 5 == 0 ? -0.0 : std::ldexp(1.0 + q, -q);
  a[3] = std::numeric_limits<double>::quiet_NaN();
  // Every index 0 to 15 in every lane across the cases, repeats included (the owners of one
  // row repeat).
  for (int c = 0; c < 64; ++c) {
    const std::int32_t idx[4] = {c % 16, (c / 4) % 16, (c * 3) % 16, (c * 5 + 1) % 16};
    alignas(32) double from_memory[4], from_vector[4];
    _mm256_store_pd(from_memory, avx2::load4(a.data(), idx));
    _mm256_store_pd(from_vector,
                    avx2::load4(a.data(), _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx))));
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(bits(from_memory[l]), bits(a[idx[l]])) << "case " << c << " lane " << l;
      EXPECT_EQ(bits(from_vector[l]), bits(a[idx[l]])) << "case " << c << " lane " << l;
    }
  }
}

#else
TEST(Avx2Lanes, NotInThisBuild) {
  GTEST_SKIP() << "this build has no AVX2 path (AVX-512 or no AVX2)";
}
#endif

}  // namespace
