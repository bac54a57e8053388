#pragma once
#include <cstddef>
#include <new>
#include <type_traits>
#include <vector>

namespace silodem {

/// Allocator of the time step's arrays (per particle, per list entry): each array starts on a
/// cache line and is followed by kGuardBytes that no other array uses.
///
/// Why: a core that streams to the end of an array has its hardware prefetcher read on
/// past it, about 1.5 KB on the Zen 5 machine here and across 4 KB pages in the huge-page
/// heap. Packed back to back, those lines are the first particles of the next array, which
/// belong to another thread: in every step they then crossed between the cores, and the
/// first block of the team's first run took twice as long (bench/RESULTS.md, 2026-12-22).
/// The guard is never touched, so it costs address space, not cache.
template <class T>
class PrefetchGuardAllocator {
 public:
  using value_type = T;
  static constexpr std::size_t kLineBytes = 64;
  static constexpr std::size_t kGuardBytes = 4096;

  PrefetchGuardAllocator() noexcept = default;
  template <class U>
  PrefetchGuardAllocator(const PrefetchGuardAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > (static_cast<std::size_t>(-1) - kGuardBytes - kLineBytes) / sizeof(T))
      throw std::bad_array_new_length();
    return static_cast<T*>(::operator new(padded_bytes(n), std::align_val_t{kLineBytes}));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    ::operator delete(p, padded_bytes(n), std::align_val_t{kLineBytes});
  }

  template <class U>
  bool operator==(const PrefetchGuardAllocator<U>&) const noexcept {
    return true;
  }

  /// What an array of n elements takes: whole lines for the elements (the next allocation
  /// cannot share the last one), then the guard.
  static std::size_t padded_bytes(std::size_t n) {
    return (n * sizeof(T) + kLineBytes - 1) / kLineBytes * kLineBytes + kGuardBytes;
  }
};

/// A std::vector for the time step's arrays (PrefetchGuardAllocator).
template <class T>
using GuardedVector = std::vector<T, PrefetchGuardAllocator<T>>;

/// Bytes a vector holds on the heap: its capacity, and for a time-step array also the line
/// rounding and the guard (the memory per particle reported counts them).
template <class T, class A>
std::size_t heap_bytes(const std::vector<T, A>& v) {
  if constexpr (std::is_base_of_v<PrefetchGuardAllocator<T>, A>)
    return v.capacity() == 0 ? 0 : PrefetchGuardAllocator<T>::padded_bytes(v.capacity());
  else
    return v.capacity() * sizeof(T);
}

}  // namespace silodem
