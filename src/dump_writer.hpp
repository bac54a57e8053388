#pragma once
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "step_observer.hpp"

namespace silodem {

/// Appends LAMMPS text dump frames (id x y vx vy omegaz) every `every` steps and at `steps`.
class DumpWriter : public StepObserver {
 public:
  DumpWriter(const std::string& path, Step every, const std::vector<Step>& steps,
             bool include_frozen, const Domain& box);
  void on_start(const Simulation& sim) override { maybe_write(sim); }
  void on_step(const Simulation& sim) override { maybe_write(sim); }
  bool reads_state_after(const Simulation&, Step s) const override { return due(s); }
  std::size_t frames() const { return frames_; }

 private:
  bool due(Step n) const { return (every_ > 0 && n % every_ == 0) || steps_.count(n); }
  void maybe_write(const Simulation& sim);

  std::ofstream out_;
  std::string path_;
  Step every_;
  std::set<Step> steps_;
  bool include_frozen_;
  Domain box_;
  std::size_t frames_ = 0;
};

/// Drops the frames of a dump file whose step is >= step (a resumed run writes them again);
/// the file is rewritten atomically. A missing file is left missing.
void truncate_dump_from(const std::string& path, Step step);

}  // namespace silodem
