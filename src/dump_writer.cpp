#include "dump_writer.hpp"

#include "atomic_file.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "lammps_io.hpp"

namespace silodem {

DumpWriter::DumpWriter(const std::string& path, Step every, const std::vector<Step>& steps,
                       bool include_frozen, const Domain& box)
    : path_(path), every_(every), steps_(steps.begin(), steps.end()),
      include_frozen_(include_frozen), box_(box) {}

void DumpWriter::maybe_write(const Simulation& sim) {
  const Step n = sim.step_count();
  if (!due(n)) return;
  if (!out_.is_open()) {
    out_.open(path_, std::ios::out | std::ios::app);
    if (!out_) throw std::runtime_error(fmt::format("cannot write the dump file {}", path_));
  }
  write_lammps_dump_frame(out_, sim.store(), n, box_.x_lo, box_.x_hi, box_.y_lo, box_.y_hi,
                          include_frozen_);
  out_.flush();
  if (!out_) throw std::runtime_error(fmt::format("writing the dump file {} failed", path_));
  ++frames_;
}

void truncate_dump_from(const std::string& path, Step step) {
  std::ifstream in(path);
  if (!in) return;
  std::string out, line;
  bool keep = true;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      std::string s;
      if (!std::getline(in, s)) break;
      try {
        keep = std::stoll(s) < step;
      } catch (const std::exception&) {
        keep = false;  // a partial frame from a kill
      }
      if (keep) out += line + "\n" + s + "\n";
      continue;
    }
    if (keep) out += line + "\n";
  }
  in.close();
  write_file_atomically(path, out);
}

}  // namespace silodem
