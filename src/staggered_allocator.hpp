#pragma once
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>
#include <vector>

#include "array_arena.hpp"

namespace silodem {

/// An allocator for the step's arrays: from the huge-page ArrayArena, each array of a family
/// starting at its own distance from a 4096-byte boundary (array `slot` of `count` at
/// 64 + slot * (about 4032 / count) bytes, in whole cache lines). The arena's blocks all
/// start on a page, and element i of arrays on the same low 12 address bits made the step
/// 11 % slower on one thread (the core matches loads against stores in flight, and picks
/// the L1 set, by those bits; bench/RESULTS.md, 2026-12-25 from 15:06 UTC). Every array is
/// aligned to a cache line, so no 64-byte vector load straddles two lines. Any instance
/// frees any array (the line before it records its block), so all compare equal; a copy
/// assigned to an array keeps the array's slot, a move or a swap brings the memory's.
/// Families hold at most 63 arrays (a line apart).
template <class T>
class StaggeredAllocator {
 public:
  using value_type = T;
  using propagate_on_container_copy_assignment = std::false_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  using is_always_equal = std::true_type;

  static constexpr std::size_t kLine = 64;

  constexpr StaggeredAllocator() noexcept = default;
  constexpr StaggeredAllocator(int slot, int count) noexcept
      : offset_(kLine + static_cast<std::size_t>(slot > 0 ? slot : 0) * stride(count)) {}
  template <class U>
  constexpr StaggeredAllocator(const StaggeredAllocator<U>& o) noexcept : offset_(o.offset()) {}

  /// Where this allocator's arrays start, in bytes past a 4096-byte boundary.
  constexpr std::size_t offset() const noexcept { return offset_; }

  T* allocate(std::size_t n) {
    if (n > (std::numeric_limits<std::size_t>::max() / 2 - offset_) / sizeof(T))
      throw std::bad_array_new_length{};
    const std::size_t bytes = offset_ + n * sizeof(T);
    void* block = ArrayArena::instance().allocate(bytes);
    Header h{block, bytes};
    if (block == nullptr) {
      // No region could be mapped: the C heap (the same placement, on a page).
      block = std::aligned_alloc(ArrayArena::kPage,
                                 (bytes + ArrayArena::kPage - 1) / ArrayArena::kPage *
                                     ArrayArena::kPage);
      if (block == nullptr) throw std::bad_alloc{};
      h = {block, 0};
    }
    char* const array = static_cast<char*>(block) + offset_;
    ::new (static_cast<void*>(array - sizeof(Header))) Header(h);
    return reinterpret_cast<T*>(array);
  }
  void deallocate(T* p, std::size_t) noexcept {
    Header h;
    std::memcpy(&h, reinterpret_cast<const char*>(p) - sizeof(Header), sizeof(Header));
    if (h.bytes == 0)
      std::free(h.block);
    else
      ArrayArena::instance().deallocate(h.block, h.bytes);
  }

  friend constexpr bool operator==(const StaggeredAllocator&, const StaggeredAllocator&) noexcept {
    return true;
  }

 private:
  /// The block an array lies in, in the line before the array (bytes 0: from the C heap).
  struct Header {
    void* block;
    std::size_t bytes;
  };
  static_assert(sizeof(Header) <= kLine);

  /// Whole lines between neighbouring slots of a family of `count` arrays.
  static constexpr std::size_t stride(int count) noexcept {
    const std::size_t n = count > 0 ? static_cast<std::size_t>(count) : 1;
    return (ArrayArena::kPage - kLine) / n / kLine * kLine;
  }

  std::size_t offset_ = kLine;
};

/// A std::vector placed by StaggeredAllocator.
template <class T>
using StaggeredVector = std::vector<T, StaggeredAllocator<T>>;

/// Makes `a` an empty array in slot `slot` of a family of `count`.
template <class Vector>
void give_slot(Vector& a, int slot, int count) {
  a = Vector(typename Vector::allocator_type(slot, count));
}

/// Makes the (empty) arrays one family, in slots 0, 1, ... in the order given.
template <class... Vectors>
void make_family(Vectors&... arrays) {
  int slot = 0;
  (give_slot(arrays, slot++, static_cast<int>(sizeof...(Vectors))), ...);
}

}  // namespace silodem
