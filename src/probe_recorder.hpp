#pragma once
#include <string>

#include "csv_log.hpp"
#include "stateful.hpp"
#include "step_observer.hpp"
#include "velocity_probe.hpp"

namespace silodem {

/// Samples the velocity probe and writes probe.csv (step, time, grains, v, u).
class ProbeRecorder : public StepObserver, public Stateful {
 public:
  ProbeRecorder(const std::string& csv, double cx, double cy, double box, double interval);
  void on_step(const Simulation& sim) override;
  void on_start(const Simulation& sim) override { on_step(sim); }
  bool reads_state_after(const Simulation& sim, Step s) const override {
    return probe_.due(sim.time_at(s));
  }

  std::string state_name() const override { return "probe"; }
  void save_state(std::vector<double>& f64, std::vector<std::int64_t>& i64) const override {
    probe_.save(f64, i64);
  }
  void load_state(const std::vector<double>& f64, const std::vector<std::int64_t>& i64) override {
    probe_.load(f64, i64);
  }

 private:
  CsvLog csv_;
  VelocityProbe probe_;
};

}  // namespace silodem
