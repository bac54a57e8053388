#pragma once
// What the two-CPU benchmarks share (core_latency_bench, prefetch_spill_bench): pinning a
// thread to a CPU, a flag on its own cache line and the pause of a spin-wait.
#include <pthread.h>
#include <sched.h>

#include <atomic>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace silodem::bench {

/// An atomic on a cache line of its own, so that waiting on it shares nothing else.
struct alignas(64) Flag {
  std::atomic<long> value{0};
};

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

/// Pins the calling thread to one CPU; false if the CPU is not available.
inline bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

}  // namespace silodem::bench
