#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "array_arena.hpp"
#include "huge_page_heap.hpp"
#include "staggered_allocator.hpp"
#include "test_support.hpp"

namespace silodem {
namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// The arena hands out whole pages, reuses what is freed and merges free neighbours: a run
// that rebuilds its arrays thousands of times must not map more with each rebuild.
TEST(ArrayArena, ReusesFreedBlocksAndMergesNeighbours) {
  ArrayArena arena(false);
  void* a = arena.allocate(10000);
  void* b = arena.allocate(3 * ArrayArena::kPage);
  void* c = arena.allocate(1);
  ASSERT_NE(a, nullptr);
  for (void* p : {a, b, c}) EXPECT_EQ(address(p) % ArrayArena::kPage, 0u);
  const std::size_t mapped = arena.mapped_bytes();
  // 10000 bytes take 3 pages: b starts right after them.
  EXPECT_EQ(address(b) - address(a), 3 * ArrayArena::kPage);
  arena.deallocate(a, 10000);
  arena.deallocate(b, 3 * ArrayArena::kPage);
  // a and b merged: a block of 6 pages fits where they were.
  EXPECT_EQ(arena.allocate(6 * ArrayArena::kPage), a);
  for (int k = 0; k < 1000; ++k) arena.deallocate(arena.allocate(200000), 200000);
  EXPECT_EQ(arena.mapped_bytes(), mapped) << "freed blocks must be reused, not mapped anew";
  arena.deallocate(c, 1);
}

// A block larger than a region gets a region of its own.
TEST(ArrayArena, MapsARegionForALargeBlock) {
  ArrayArena arena(false);
  const std::size_t big = std::size_t{100} << 20;
  char* p = static_cast<char*>(arena.allocate(big));
  ASSERT_NE(p, nullptr);
  p[0] = 1;
  p[big - 1] = 2;  // the whole block is mapped
  EXPECT_GE(arena.mapped_bytes(), big);
  arena.deallocate(p, big);
  EXPECT_EQ(arena.free_bytes(), arena.mapped_bytes());
}

/// What /proc/self/smaps says of the mapping that holds p (-1 where it says nothing).
struct Mapping {
  long rss_kb = -1, huge_kb = -1;
  int thp_eligible = -1;
};
Mapping mapping_of(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  Mapping m;
  while (std::getline(smaps, line)) {
    unsigned long lo = 0, hi = 0;
    // A mapping's first line: "lo-hi perms offset dev inode [path]" (fields hold a colon).
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find(':') > line.find(' ')) {
      if (inside) break;
      inside = address(p) >= lo && address(p) < hi;
      continue;
    }
    if (!inside) continue;
    std::sscanf(line.c_str(), "Rss: %ld", &m.rss_kb);
    std::sscanf(line.c_str(), "AnonHugePages: %ld", &m.huge_kb);
    std::sscanf(line.c_str(), "THPeligible: %d", &m.thp_eligible);
  }
  return m;
}

// A large freed block goes back to the kernel (as glibc unmaps its large blocks), or a
// million-particle run's peak would hold every array size it ever freed.
TEST(ArrayArena, GivesLargeFreedBlocksBack) {
  ArrayArena arena(false);
  const std::size_t big = std::size_t{16} << 20;
  char* p = static_cast<char*>(arena.allocate(big));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, big);
  const long touched = mapping_of(p).rss_kb;
  EXPECT_GE(touched, 16 * 1024);
  arena.deallocate(p, big);
  // All but the huge pages at its two ends (at most 2 MB each) left.
  EXPECT_LE(mapping_of(p).rss_kb, touched - 12 * 1024);
}

// The point of the arena: the step's arrays on huge pages. The kernel says so in smaps
// (a real mapping of this process, not a flag of ours).
TEST(ArrayArena, ArraysAreEligibleForHugePages) {
  if (!kernel_offers_huge_pages()) GTEST_SKIP() << "transparent huge pages are off here";
  ArrayArena arena(true);
  const std::size_t bytes = 4 * ArrayArena::kHugePage;
  char* p = static_cast<char*>(arena.allocate(bytes));
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(address(p) % ArrayArena::kHugePage, 0u) << "a region starts on a huge page";
  std::memset(p, 1, bytes);
  const Mapping m = mapping_of(p);
  EXPECT_EQ(m.thp_eligible, 1) << "the region must be eligible for transparent huge pages";
  // Whether the kernel found free huge pages at the fault is its business: the eligibility
  // above is the arena's part. Print what it did.
  std::printf("arena region: AnonHugePages %ld kB for %zu kB touched\n", m.huge_kb, bytes / 1024);
  arena.deallocate(p, bytes);
}

// Arrays of one family never share their low 12 address bits, and each starts on a line.
TEST(StaggeredAllocator, FamilyMembersStartOnDistinctLinesOfAPage) {
  constexpr int kCount = 21;
  std::vector<StaggeredVector<double>> family;
  for (int slot = 0; slot < kCount; ++slot)
    family.emplace_back(StaggeredVector<double>(1000, 0.0, StaggeredAllocator<double>(slot, kCount)));
  std::set<std::uintptr_t> offsets;
  for (const auto& a : family) {
    EXPECT_EQ(address(a.data()) % 64, 0u);
    offsets.insert(address(a.data()) % ArrayArena::kPage);
  }
  EXPECT_EQ(offsets.size(), static_cast<std::size_t>(kCount));
  // At least 3 lines apart (4032 bytes / 21 slots, in whole lines).
  EXPECT_GE(*std::next(offsets.begin()) - *offsets.begin(), 192u);
}

// The slot belongs to the array: a copy assigned keeps it, growth keeps it, a move brings
// the moved memory's.
TEST(StaggeredAllocator, ArraysKeepTheirSlotThroughCopiesAndGrowth) {
  const StaggeredAllocator<double> s3(3, 8), s5(5, 8);
  StaggeredVector<double> a(100, 1.0, s3), b(100, 2.0, s5);
  const std::uintptr_t a_off = address(a.data()) % ArrayArena::kPage;
  const std::uintptr_t b_off = address(b.data()) % ArrayArena::kPage;
  ASSERT_NE(a_off, b_off);
  a = b;  // copy: a keeps its slot
  EXPECT_EQ(address(a.data()) % ArrayArena::kPage, a_off);
  EXPECT_EQ(a[99], 2.0);
  a.resize(100000, 3.0);  // reallocated in its own slot
  EXPECT_EQ(address(a.data()) % ArrayArena::kPage, a_off);
  StaggeredVector<double> c(std::move(b));
  EXPECT_EQ(address(c.data()) % ArrayArena::kPage, b_off);
  c.resize(200000);
  EXPECT_EQ(address(c.data()) % ArrayArena::kPage, b_off) << "the move brought b's slot";
}

// The particle store's arrays and the near list's per-entry arrays are the families.
TEST(StaggeredAllocator, StoreAndListArraysAreStaggered) {
  const LammpsData d = read_lammps_data(test::data_path("settled_w40_mu0.1.data"), 2);
  Simulation sim(test::reference_params(d), test::store_from(d));
  sim.setup();
  sim.step();
  const ParticleStore& s = sim.store();
  const std::vector<const void*> store_arrays = {
      s.id.data(),     s.frozen.data(),      s.x.data(),       s.y.data(),       s.vx.data(),
      s.vy.data(),     s.omega.data(),       s.fx.data(),      s.fy.data(),      s.torque.data(),
      s.radius.data(), s.mass.data(),        s.inv_mass.data(), s.inv_inertia.data(),
      s.wall_sx.data(), s.wall_sy.data(),    s.floor_sx.data(), s.floor_sy.data(),
      s.x_build.data(), s.y_build.data(),    s.exited.data()};
  std::set<std::uintptr_t> offsets;
  for (const void* p : store_arrays) offsets.insert(address(p) % ArrayArena::kPage);
  EXPECT_EQ(offsets.size(), store_arrays.size()) << "after a setup, a rebuild and a step";
  const NeighborList& l = sim.list();
  const std::vector<const void*> entry_arrays = {l.partner.data(), l.pair_owner.data(),
                                                 l.meff.data(),    l.radius_j.data(),
                                                 l.hist_x.data(),  l.hist_y.data(),
                                                 l.source.data()};
  offsets.clear();
  for (const void* p : entry_arrays) offsets.insert(address(p) % ArrayArena::kPage);
  EXPECT_EQ(offsets.size(), entry_arrays.size());
}

}  // namespace
}  // namespace silodem
