#pragma once
// Times one run in chunks taken on 1 thread and on a team of n in turn (reference_scene's
// --alternate-threads): neighbouring chunks share the host's state, which drifts within
// seconds, so their ratio is the team's speed-up with the drift taken out. The state is the
// same bits whatever team takes a chunk (ARCHITECTURE.md, the contract).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "simulation.hpp"

namespace silodem::bench {

class AlternatingTeams {
 public:
  explicit AlternatingTeams(int team) : team_(team) {}

  /// `steps` steps in chunks of `chunk`, the first on 1 thread, the next on the team, ...
  void run(Simulation& sim, long steps, long chunk, const std::function<bool()>& between,
           const Simulation::StateReads& reads) {
    const int before = omp_get_max_threads();
    for (long done = 0, c = 0; done < steps; ++c) {
      const long k = std::min(chunk, steps - done);
      omp_set_num_threads(c % 2 == 0 ? 1 : team_);
      const auto t0 = std::chrono::steady_clock::now();
      sim.advance(k, between, reads);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      (c % 2 == 0 ? one_ : many_).push_back(s / static_cast<double>(k));
      done += k;
    }
    omp_set_num_threads(before);
  }

  /// Each team's ns per particle-step over its chunks, and the median and quartiles of each
  /// team chunk's speed-up over the mean of the 1-thread chunks either side of it (the two
  /// cancel a drift that is linear over the three).
  void print(double particles) const {
    std::vector<double> ratio;
    for (std::size_t i = 0; i + 1 < one_.size() && i < many_.size(); ++i)
      ratio.push_back(0.5 * (one_[i] + one_[i + 1]) / many_[i]);
    std::sort(ratio.begin(), ratio.end());
    const auto at = [&](double q) {
      return ratio.empty() ? 0.0 : ratio[static_cast<std::size_t>(q * (ratio.size() - 1) + 0.5)];
    };
    std::printf(
        "alternating threads=1 ns_per_particle_step=%.3f threads=%d ns_per_particle_step=%.3f "
        "chunk_pairs=%zu speedup_median=%.3f speedup_q1=%.3f speedup_q3=%.3f\n",
        mean(one_) * 1e9 / particles, team_, mean(many_) * 1e9 / particles, ratio.size(), at(0.5),
        at(0.25), at(0.75));
  }

 private:
  static double mean(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }

  int team_;
  std::vector<double> one_, many_;  // seconds per step of each chunk
};

}  // namespace silodem::bench
