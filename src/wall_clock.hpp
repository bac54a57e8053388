#pragma once
#include <chrono>

namespace silodem {

/// Wall seconds since t0 on the steady clock (timings only, never results).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace silodem
