#pragma once
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "simulation.hpp"

namespace silodem {

/// One sample of the probe box.
struct ProbeSample {
  Step step;
  double time;
  long grains;   // grains in the box now that were also there (and not recirculated) before
  double v;      // |<c>|, c = displacement between successive snapshots / interval
  double u;      // sqrt(var c_x + var c_y)
};

/// Mean and rms velocity in a box (scene.md: 10 d x 10 d centred 10 d above the small
/// orifice), from displacements between successive snapshots every `interval` tau, as in the
/// paper. A grain counts if its centre is in the box at the sample and it was near the box at
/// the previous snapshot; a displacement longer than the box (a recirculated grain) is dropped.
class VelocityProbe {
 public:
  VelocityProbe(double cx, double cy, double size, double interval);

  /// Takes a snapshot if a sample is due at this step; returns true when `sample` was set.
  bool update(const Simulation& sim, ProbeSample& sample);
  /// Whether a sample is due at time t (update then reads the state).
  bool due(double t) const { return t >= static_cast<double>(next_sample_) * interval_; }
  double interval() const { return interval_; }

  /// Previous snapshot (ids and positions) as flat arrays for checkpoints, and back.
  void save(std::vector<double>& f64, std::vector<std::int64_t>& i64) const;
  void load(const std::vector<double>& f64, const std::vector<std::int64_t>& i64);

 private:
  double cx_, cy_, half_, interval_;
  double last_time_ = -1;  // time of the previous snapshot (< 0: none yet)
  std::int64_t next_sample_ = 0;
  std::unordered_map<ParticleId, std::array<double, 2>> prev_;
};

}  // namespace silodem
