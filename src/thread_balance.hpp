#pragma once
#include <map>
#include <vector>

#include "sweep_timing.hpp"

namespace silodem {

/// Shares of the fused step's work per thread, in proportion to each thread's measured speed
/// (estimated work units per second of its sweep), smoothed over some tens of steps. The two
/// vCPUs of the benchmark machine differ by up to a fifth in speed, and an even split leaves
/// the faster one waiting at the end of every step. Which thread takes a block never changes a
/// result, so neither do the shares: they move only where the time goes.
class ThreadBalance {
 public:
  /// Fractions of the work for a team of nt (equal until measured; they sum to 1). A team
  /// size met before starts from the speeds it had then: a run that alternates team sizes
  /// (silodem_param_ab's threads=1 against threads=2) would else begin every round even.
  const std::vector<double>& shares(int nt);
  /// The shares as last computed (empty before the first parallel sweep).
  const std::vector<double>& current() const { return shares_; }
  /// Thread t's sweep of `work` units took `seconds` (each thread its own slot, in the region).
  void record(int t, long work, double seconds);
  /// Folds the recorded sweeps into the speeds and the shares (once per step, by one thread
  /// while the others wait).
  void update();
  /// The recorded sweeps' statistics since the team last changed size.
  const SweepTiming& timing() const { return timing_; }
  /// The last step that timing() counted: each thread's share of the work in it and its
  /// sweep's seconds (empty before the first).
  const std::vector<double>& last_shares() const { return last_shares_; }
  const std::vector<double>& last_seconds() const { return last_seconds_; }

 private:
  void set_shares_from_speeds();

  std::vector<double> speed_, shares_, seconds_;
  std::map<int, std::vector<double>> speeds_of_team_;  // the other team sizes' speeds
  std::vector<double> last_shares_, last_seconds_;
  SweepTiming timing_;
  std::vector<long> work_;
};

}  // namespace silodem
