// The time step's arrays (GuardedVector, guarded_vector.hpp): each starts on a cache line, and
// no other array starts within the guard after its end, so a prefetcher streaming off the end
// of one array does not reach the first elements of the next (another thread's block).
#include "guarded_vector.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "default_init_vector.hpp"
#include "particle_store.hpp"

namespace silodem {
namespace {

constexpr std::size_t kGuard = PrefetchGuardAllocator<double>::kGuardBytes;

struct Extent {
  std::uintptr_t begin, end;  // the elements' bytes (capacity)
  std::string name;
};

template <class V>
Extent extent_of(const V& v, std::string name) {
  const auto b = reinterpret_cast<std::uintptr_t>(v.data());
  return {b, b + v.capacity() * sizeof(typename V::value_type), std::move(name)};
}

/// Every array starts on a line, and every other array starts at least the guard past its end
/// (or lies wholly before it).
void expect_guarded(const std::vector<Extent>& arrays) {
  for (const Extent& a : arrays) {
    EXPECT_EQ(a.begin % 64, 0u) << a.name << " does not start on a cache line";
    for (const Extent& b : arrays) {
      if (&a == &b || b.begin < a.begin) continue;
      EXPECT_GE(b.begin - a.end, kGuard) << b.name << " starts " << (b.begin - a.end)
                                         << " bytes after the end of " << a.name;
    }
  }
}

TEST(GuardedVector, ArraysOfEverySizeAreLineAlignedAndGuarded) {
  // Sizes around a line and a page, as small scenes and the reference scene's arrays have;
  // allocated one after another, where a plain heap packs them back to back.
  std::vector<GuardedVector<double>> doubles;
  std::vector<DefaultInitVector<std::int32_t>> indices;
  std::vector<GuardedVector<std::uint8_t>> flags;
  for (std::size_t n : {1, 7, 8, 9, 511, 512, 513, 7162, 13145}) {
    doubles.emplace_back(n, 1.0);
    indices.emplace_back(n);
    flags.emplace_back(n, 0);
  }
  std::vector<Extent> all;
  for (std::size_t k = 0; k < doubles.size(); ++k) {
    all.push_back(extent_of(doubles[k], "doubles " + std::to_string(k)));
    all.push_back(extent_of(indices[k], "indices " + std::to_string(k)));
    all.push_back(extent_of(flags[k], "flags " + std::to_string(k)));
  }
  expect_guarded(all);
}

TEST(GuardedVector, TheParticleStoresArraysAreGuardedFromEachOther) {
  ParticleStore s;
  for (int i = 0; i < 7162; ++i) s.add({.id = i, .x = 0.5 * i, .y = 1.0});
  expect_guarded({extent_of(s.x, "x"), extent_of(s.y, "y"), extent_of(s.vx, "vx"),
                  extent_of(s.vy, "vy"), extent_of(s.omega, "omega"), extent_of(s.fx, "fx"),
                  extent_of(s.fy, "fy"), extent_of(s.torque, "torque"),
                  extent_of(s.radius, "radius"), extent_of(s.inv_mass, "inv_mass"),
                  extent_of(s.inv_inertia, "inv_inertia"), extent_of(s.x_build, "x_build"),
                  extent_of(s.y_build, "y_build"), extent_of(s.id, "id")});
}

TEST(GuardedVector, HeapBytesCountTheRoundingAndTheGuard) {
  const GuardedVector<double> a(9);  // 72 bytes: two lines, then the guard
  EXPECT_EQ(heap_bytes(a), 128 + kGuard);
  EXPECT_EQ(heap_bytes(GuardedVector<double>{}), 0u);
  const std::vector<double> plain(9);
  EXPECT_EQ(heap_bytes(plain), 72u);
  ParticleStore s;
  for (int i = 0; i < 100; ++i) s.add({.id = i});
  // The store's 21 arrays, each with its guard.
  EXPECT_GE(s.bytes(), 21 * kGuard);
}

TEST(GuardedVector, CopiesAndGrowthKeepTheElements) {
  GuardedVector<double> a;
  for (int i = 0; i < 10000; ++i) a.push_back(i * 0.5);  // reallocates through the allocator
  const GuardedVector<double> b = a;
  ASSERT_EQ(b.size(), 10000u);
  for (int i = 0; i < 10000; ++i) ASSERT_EQ(b[i], i * 0.5);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % 64, 0u);
}

}  // namespace
}  // namespace silodem
