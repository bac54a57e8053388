#include "probe_recorder.hpp"

#include <fmt/format.h>

namespace silodem {

ProbeRecorder::ProbeRecorder(const std::string& csv, double cx, double cy, double box,
                             double interval)
    : probe_(cx, cy, box, interval) {
  csv_.open(csv, "step,time,grains,v,u");
}

void ProbeRecorder::on_step(const Simulation& sim) {
  ProbeSample s{};
  if (probe_.update(sim, s))
    csv_.row(fmt::format("{},{:.10g},{},{:.10g},{:.10g}", s.step, s.time, s.grains, s.v, s.u));
}

}  // namespace silodem
