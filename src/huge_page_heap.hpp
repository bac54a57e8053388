#pragma once

namespace silodem {

/// The name of the environment variable that turns the huge-page heap off ("0").
inline constexpr const char* kHugePagesEnv = "SILODEM_HUGE_PAGES";

/// Re-executes the program (same pid, arguments and environment) once with glibc's
/// glibc.malloc.hugetlb=1 added to GLIBC_TUNABLES, so that malloc asks the kernel for
/// transparent huge pages: the particle and list arrays of a step then share a few 2 MB pages
/// instead of hundreds of 4 KB ones (fewer TLB misses; bench/RESULTS.md). Changes no result.
/// Returns without doing anything when the tunable is already set (by the user or by the
/// re-execution), when SILODEM_HUGE_PAGES=0, when the kernel has transparent huge pages off,
/// under valgrind (which the new image would escape), or when the re-execution fails. Call
/// first thing in main().
void reexec_with_huge_page_heap(char** argv);

/// Whether the kernel gives transparent huge pages to memory that asks (madvise or always).
bool kernel_offers_huge_pages();

/// Whether SILODEM_HUGE_PAGES=0 turns huge pages off (the heap's and the array arena's).
bool huge_pages_switched_off();

}  // namespace silodem
