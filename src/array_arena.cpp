#include "array_arena.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <iterator>

#include "huge_page_heap.hpp"

namespace silodem {

namespace {

/// Regions of at least this size: a run maps a few, each holding many arrays.
constexpr std::size_t kRegion = std::size_t{64} << 20;
/// Free blocks at least this large give their whole huge pages back to the kernel, as
/// glibc unmaps its large blocks: a million-particle run frees arrays of megabytes at every
/// rebuild, and keeping them raised its peak resident size by a tenth.
constexpr std::size_t kGiveBack = std::size_t{2} << 20;

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

}  // namespace

ArrayArena& ArrayArena::instance() {
  static ArrayArena* const arena = new ArrayArena(!huge_pages_switched_off());
  return *arena;
}

ArrayArena::ArrayArena(bool advise_huge_pages) : advise_(advise_huge_pages) {}

bool ArrayArena::map_region(std::size_t at_least) {
  const std::size_t size = round_up(std::max(at_least, kRegion), kHugePage);
  // Mapped one huge page longer, then trimmed to a 2 MB-aligned start.
  void* raw = mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (raw == MAP_FAILED) return false;
  char* const base = static_cast<char*>(raw);
  char* const start = reinterpret_cast<char*>(
      round_up(reinterpret_cast<std::uintptr_t>(base), kHugePage));
  if (start > base) munmap(base, static_cast<std::size_t>(start - base));
  const std::size_t tail = static_cast<std::size_t>(base + size + kHugePage - (start + size));
  if (tail > 0) munmap(start + size, tail);
  if (advise_) madvise(start, size, MADV_HUGEPAGE);  // advice only: fine if refused
  mapped_ += size;
  add_free(start, size);
  return true;
}

void ArrayArena::add_free(char* p, std::size_t n) {
  // Merged with the free blocks just before and after it.
  auto next = free_by_address_.lower_bound(p);
  if (next != free_by_address_.begin()) {
    const auto prev = std::prev(next);
    if (prev->first + prev->second == p) {
      p = prev->first;
      n += prev->second;
      take_free(prev);
    }
  }
  if (next != free_by_address_.end() && p + n == next->first) {
    n += next->second;
    take_free(next);
  }
  free_by_address_.emplace(p, n);
  free_by_size_.emplace(n, p);
  free_ += n;
}

void ArrayArena::take_free(std::map<char*, std::size_t>::iterator it) {
  const auto [lo, hi] = free_by_size_.equal_range(it->second);
  for (auto s = lo; s != hi; ++s)
    if (s->second == it->first) {
      free_by_size_.erase(s);
      break;
    }
  free_ -= it->second;
  free_by_address_.erase(it);
}

void* ArrayArena::allocate(std::size_t bytes) {
  const std::size_t n = round_up(bytes > 0 ? bytes : 1, kPage);
  const std::lock_guard<std::mutex> lock(mutex_);
  auto fit = free_by_size_.lower_bound(n);
  if (fit == free_by_size_.end()) {
    if (!map_region(n)) return nullptr;
    fit = free_by_size_.lower_bound(n);
  }
  char* const p = fit->second;
  const std::size_t have = fit->first;
  take_free(free_by_address_.find(p));
  if (have > n) add_free(p + n, have - n);
  return p;
}

void ArrayArena::deallocate(void* block, std::size_t bytes) {
  if (block == nullptr) return;
  char* const p = static_cast<char*>(block);
  const std::size_t n = round_up(bytes > 0 ? bytes : 1, kPage);
  const std::lock_guard<std::mutex> lock(mutex_);
  add_free(p, n);
  if (n < kGiveBack) return;
  // The freed block's whole huge pages (its free neighbours' stay: they were given back when
  // freed, if large). They come back zeroed when touched again.
  char* const lo = reinterpret_cast<char*>(round_up(reinterpret_cast<std::uintptr_t>(p), kHugePage));
  char* const hi = reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(p + n) / kHugePage * kHugePage);
  if (hi > lo) madvise(lo, static_cast<std::size_t>(hi - lo), MADV_DONTNEED);
}

std::size_t ArrayArena::mapped_bytes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return mapped_;
}

std::size_t ArrayArena::free_bytes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return free_;
}

}  // namespace silodem
