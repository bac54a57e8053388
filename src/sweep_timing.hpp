#pragma once
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace silodem {

/// Statistics of the fused sweep's per-thread times, step by step: each thread's mean and
/// standard deviation, and the mean spread (slowest minus fastest thread), which is how long
/// the faster threads wait at each step's hand-over. A spread far above the difference of the
/// means says the threads' times vary from step to step (other guests on the host), which no
/// balance of the shares can remove.
class SweepTiming {
 public:
  /// One step's sweep seconds, one per thread (ignored unless every thread has a time).
  void add_step(std::span<const double> seconds) {
    if (seconds.empty() || std::any_of(seconds.begin(), seconds.end(),
                                       [](double s) { return !(s > 0.0); }))
      return;
    if (mean_.size() != seconds.size()) {
      *this = SweepTiming{};
      mean_.assign(seconds.size(), 0.0);
      m2_.assign(seconds.size(), 0.0);
    }
    ++steps_;
    const double n = static_cast<double>(steps_);
    // Welford's update: stable over millions of steps.
    for (std::size_t t = 0; t < seconds.size(); ++t) {
      const double d = seconds[t] - mean_[t];
      mean_[t] += d / n;
      m2_[t] += d * (seconds[t] - mean_[t]);
    }
    const auto [lo, hi] = std::minmax_element(seconds.begin(), seconds.end());
    spread_sum_ += *hi - *lo;
    longest_sum_ += *hi;
  }

  long steps() const { return steps_; }
  int threads() const { return static_cast<int>(mean_.size()); }
  double mean(int t) const { return mean_[t]; }
  /// Sample standard deviation (0 for fewer than two steps).
  double sd(int t) const {
    return steps_ > 1 ? std::sqrt(m2_[t] / static_cast<double>(steps_ - 1)) : 0.0;
  }
  double mean_spread() const { return steps_ ? spread_sum_ / static_cast<double>(steps_) : 0.0; }
  double mean_longest() const {
    return steps_ ? longest_sum_ / static_cast<double>(steps_) : 0.0;
  }

 private:
  long steps_ = 0;
  std::vector<double> mean_, m2_;
  double spread_sum_ = 0.0, longest_sum_ = 0.0;
};

}  // namespace silodem
