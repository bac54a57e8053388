#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace silodem {

/// Allocator with a fixed alignment, so that SIMD records never straddle cache lines.
template <class T, std::size_t Align>
struct AlignedAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, Align>;
  };
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, Align>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{Align}));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{Align}); }
  template <class U>
  bool operator==(const AlignedAllocator<U, Align>&) const {
    return true;
  }
};

/// A vector whose data start on a cache line.
template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T, 64>>;

}  // namespace silodem
