#pragma once
#include <cstddef>
#include <map>
#include <mutex>

namespace silodem {

/// Where the step's arrays live: regions mapped 2 MB-aligned and advised for transparent huge
/// pages, handed out in whole 4 KB pages (best fit, freed blocks merged with free
/// neighbours). glibc's huge-page heap (huge_page_heap.hpp) backs only the 2 MB-aligned
/// stretches of its heap, and the reference scene's particle arrays sat in the first,
/// unaligned 2 MB of it, on 4 KB pages (bench/RESULTS.md, 2026-12-25 from 15:06 UTC). Not
/// advised with SILODEM_HUGE_PAGES=0. Thread-safe. Freed memory returns to the arena; of
/// freed blocks of 2 MB and more the whole huge pages go back to the kernel.
class ArrayArena {
 public:
  static constexpr std::size_t kPage = 4096;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;

  /// The process's arena (never destroyed: arrays may be freed during static destruction).
  static ArrayArena& instance();

  /// A kPage-aligned block of at least `bytes` (a whole number of pages); nullptr if no
  /// region can be mapped.
  void* allocate(std::size_t bytes);
  /// Returns a block from allocate(bytes) (the same bytes).
  void deallocate(void* block, std::size_t bytes);

  /// Bytes mapped so far (every region), and of them those in free blocks.
  std::size_t mapped_bytes() const;
  std::size_t free_bytes() const;

  explicit ArrayArena(bool advise_huge_pages);
  ArrayArena(const ArrayArena&) = delete;
  ArrayArena& operator=(const ArrayArena&) = delete;

 private:
  void add_free(char* p, std::size_t n);
  void take_free(std::map<char*, std::size_t>::iterator it);
  bool map_region(std::size_t at_least);

  mutable std::mutex mutex_;
  bool advise_;
  std::size_t mapped_ = 0, free_ = 0;
  std::map<char*, std::size_t> free_by_address_;
  std::multimap<std::size_t, char*> free_by_size_;
};

}  // namespace silodem
