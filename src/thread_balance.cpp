#include "thread_balance.hpp"

#include <algorithm>
#include <numeric>

namespace silodem {

namespace {

/// Weight of the newest step in the smoothed speeds: a time constant of about 20 steps,
/// long against a step's interruptions, short against a run.
constexpr double kSmoothing = 0.05;
/// No thread's share strays beyond this factor of an even one (a stalled measurement cannot
/// starve or swamp a thread).
constexpr double kMaxSkew = 1.5;

}  // namespace

const std::vector<double>& ThreadBalance::shares(int nt) {
  if (static_cast<int>(shares_.size()) != nt) {
    if (!speed_.empty()) speeds_of_team_[static_cast<int>(speed_.size())] = speed_;
    const auto known = speeds_of_team_.find(nt);
    if (known != speeds_of_team_.end())
      speed_ = known->second;
    else
      speed_.assign(nt, 0.0);
    shares_.assign(nt, 1.0 / nt);
    seconds_.assign(nt, 0.0);
    work_.assign(nt, 0);
    set_shares_from_speeds();
  }
  return shares_;
}

void ThreadBalance::record(int t, long work, double seconds) {
  if (t >= static_cast<int>(work_.size())) return;
  work_[t] = work;
  seconds_[t] = seconds;
}

void ThreadBalance::update() {
  const int nt = static_cast<int>(shares_.size());
  if (nt <= 1) return;
  // Only the steps in which every thread swept (a fused step's sweep, not a refilter's).
  if (std::all_of(work_.begin(), work_.end(), [](long w) { return w > 0; })) {
    timing_.add_step(seconds_);
    last_shares_ = shares_;
    last_seconds_ = seconds_;
  }
  for (int t = 0; t < nt; ++t) {
    // A thread with no work or no measured time says nothing about its speed.
    if (work_[t] <= 0 || !(seconds_[t] > 0.0)) continue;
    const double s = static_cast<double>(work_[t]) / seconds_[t];
    speed_[t] = speed_[t] > 0.0 ? (1.0 - kSmoothing) * speed_[t] + kSmoothing * s : s;
  }
  for (int t = 0; t < nt; ++t) work_[t] = 0;
  set_shares_from_speeds();
}

void ThreadBalance::set_shares_from_speeds() {
  const int nt = static_cast<int>(shares_.size());
  if (std::any_of(speed_.begin(), speed_.end(), [](double v) { return !(v > 0.0); })) return;
  const double sum = std::accumulate(speed_.begin(), speed_.end(), 0.0);
  double total = 0.0;
  for (int t = 0; t < nt; ++t) {
    shares_[t] = std::clamp(speed_[t] / sum, 1.0 / (kMaxSkew * nt), kMaxSkew / nt);
    total += shares_[t];
  }
  for (double& s : shares_) s /= total;
}

}  // namespace silodem
