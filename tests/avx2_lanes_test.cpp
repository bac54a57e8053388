// The AVX2 helpers of the pair pass, against scalar references: every compaction mask, and
// the window pick at every in-window offset. Bit equality (the pair pass's contract), so NaNs
// and signed zeros are among the values.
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

TEST(Avx2Lanes, WindowPicksEachOffsetAndLoadsMatchScalarLoads) {
  std::vector<double> a(16);
  for (int q = 0; q < 16; ++q) a[q] = q % 5 == 0 ? -0.0 : std::ldexp(1.0 + q, -q);
  // Offsets of four lanes, every value 0 to 7 in every lane across the cases (including
  // repeats, as owners of one row repeat).
  for (int c = 0; c < 64; ++c) {
    const std::int32_t rel[4] = {c % 8, (c / 8) % 8, (c * 3) % 8, (c * 5 + 1) % 8};
    const __m128i vrel = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rel));
    alignas(32) double out[4], loads[4];
    _mm256_store_pd(out, avx2::Window8(vrel).pick(a.data() + 4));
    const std::int32_t idx[4] = {rel[0] + 4, rel[1] + 4, rel[2] + 4, rel[3] + 4};
    _mm256_store_pd(loads,
                    avx2::load4(a.data(), _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx))));
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(bits(out[l]), bits(a[4 + rel[l]])) << "case " << c << " lane " << l;
      EXPECT_EQ(bits(loads[l]), bits(a[4 + rel[l]])) << "case " << c << " lane " << l;
    }
  }
}

TEST(Avx2Lanes, Inside8AsksOnlyTheLiveLanes) {
  const auto v = [](int a, int b, int c, int d) { return _mm_setr_epi32(a, b, c, d); };
  EXPECT_TRUE(avx2::inside8(v(0, 3, 7, 7), avx2::first_lanes(4)));
  EXPECT_FALSE(avx2::inside8(v(0, 3, 8, 7), avx2::first_lanes(4)));
  EXPECT_FALSE(avx2::inside8(v(-1, 3, 1, 7), avx2::first_lanes(4)));
  // A dead lane's offset does not count.
  EXPECT_TRUE(avx2::inside8(v(0, 3, 1, -9), avx2::first_lanes(3)));
  EXPECT_FALSE(avx2::inside8(v(0, 30, 1, -9), avx2::first_lanes(3)));
}
#else
TEST(Avx2Lanes, NotInThisBuild) {
  GTEST_SKIP() << "this build has no AVX2 path (AVX-512 or no AVX2)";
}
#endif

}  // namespace
