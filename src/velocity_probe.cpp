#include "velocity_probe.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace silodem {

VelocityProbe::VelocityProbe(double cx, double cy, double size, double interval)
    : cx_(cx), cy_(cy), half_(0.5 * size), interval_(interval) {}

bool VelocityProbe::update(const Simulation& sim, ProbeSample& sample) {
  const double t = sim.time();
  if (!due(t)) return false;
  ++next_sample_;
  const ParticleStore& s = sim.store();
  // Grains near the box now: the snapshot the next sample's displacements start from.
  const double margin = half_ + 5.0;
  std::unordered_map<ParticleId, std::array<double, 2>> now;
  // Sample, over grains in id order so the sums have a fixed order.
  std::vector<Index> in_box;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.frozen[i]) continue;
    const double dx = std::abs(s.x[i] - cx_), dy = std::abs(s.y[i] - cy_);
    if (dx <= margin && dy <= margin) now[s.id[i]] = {s.x[i], s.y[i]};
    if (dx <= half_ && dy <= half_) in_box.push_back(static_cast<Index>(i));
  }
  std::sort(in_box.begin(), in_box.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  long n = 0;
  if (last_time_ >= 0) {
    const double dt = t - last_time_;
    for (Index i : in_box) {
      const auto it = prev_.find(s.id[i]);
      if (it == prev_.end()) continue;
      const double cx = s.x[i] - it->second[0], cy = s.y[i] - it->second[1];
      if (cx * cx + cy * cy > 4.0 * half_ * half_) continue;  // jumped: recirculated
      sx += cx / dt;
      sy += cy / dt;
      sxx += cx / dt * (cx / dt);
      syy += cy / dt * (cy / dt);
      ++n;
    }
  }
  prev_ = std::move(now);
  const bool have = last_time_ >= 0;
  last_time_ = t;
  if (!have) return false;
  sample.step = sim.step_count();
  sample.time = t;
  sample.grains = n;
  if (n == 0) {
    sample.v = sample.u = 0.0;
    return true;
  }
  const double mx = sx / n, my = sy / n;
  sample.v = std::sqrt(mx * mx + my * my);
  const double var = std::max(0.0, sxx / n - mx * mx) + std::max(0.0, syy / n - my * my);
  sample.u = std::sqrt(var);
  return true;
}

void VelocityProbe::save(std::vector<double>& f64, std::vector<std::int64_t>& i64) const {
  std::vector<ParticleId> ids;
  for (const auto& [id, p] : prev_) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  f64 = {cx_, cy_, half_, interval_, last_time_};
  i64 = {next_sample_};
  for (ParticleId id : ids) {
    i64.push_back(id);
    f64.push_back(prev_.at(id)[0]);
    f64.push_back(prev_.at(id)[1]);
  }
}

void VelocityProbe::load(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) {
  if (f64.size() < 5 || i64.empty() || f64.size() != 5 + 2 * (i64.size() - 1))
    throw std::runtime_error("probe state: inconsistent array sizes");
  cx_ = f64[0];
  cy_ = f64[1];
  half_ = f64[2];
  interval_ = f64[3];
  last_time_ = f64[4];
  next_sample_ = i64[0];
  prev_.clear();
  for (std::size_t k = 1; k < i64.size(); ++k)
    prev_[i64[k]] = {f64[5 + 2 * (k - 1)], f64[6 + 2 * (k - 1)]};
}

}  // namespace silodem
