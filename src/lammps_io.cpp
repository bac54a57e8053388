#include "lammps_io.hpp"

#include "atomic_file.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>
#include <fmt/ostream.h>

namespace silodem {

namespace {

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(fmt::format("{}:{}: {}", path, line, what));
}

std::string strip_comment(const std::string& s) {
  const auto p = s.find('#');
  return p == std::string::npos ? s : s.substr(0, p);
}

bool blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); });
}

std::vector<double> numbers(const std::string& path, int line, const std::string& text,
                            std::size_t expected, const char* section) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      fail(path, line, fmt::format("in {}: '{}' is not a number", section, tok));
    }
  }
  if (v.size() != expected)
    fail(path, line,
         fmt::format("in {}: expected {} columns, found {} (atom_style sphere: {})", section,
                     expected, v.size(),
                     expected == 10 ? "id type diameter density x y z ix iy iz"
                                    : "id vx vy vz wx wy wz"));
  return v;
}

}  // namespace

LammpsData read_lammps_data(const std::string& path, int frozen_type) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open LAMMPS data file", path));
  LammpsData d;
  std::string raw;
  int line = 0;
  long natoms = -1;
  std::getline(in, raw);  // title
  ++line;
  enum class Section { kHeader, kAtoms, kVelocities, kOther } section = Section::kHeader;
  std::unordered_map<ParticleId, std::size_t> where;
  std::size_t velocities = 0;
  bool have_x = false, have_y = false;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = strip_comment(raw);
    if (blank(text)) continue;
    std::istringstream probe(text);
    std::string first;
    probe >> first;
    const bool keyword = !first.empty() && std::isalpha(static_cast<unsigned char>(first[0]));
    if (keyword) {
      if (first == "Atoms") {
        if (raw.find("sphere") == std::string::npos && raw.find('#') != std::string::npos)
          fail(path, line, "Atoms section is not atom_style sphere (expected 'Atoms # sphere')");
        section = Section::kAtoms;
      } else if (first == "Velocities") {
        section = Section::kVelocities;
      } else {
        section = Section::kOther;  // Masses and other sections are not used
      }
      continue;
    }
    if (section == Section::kHeader) {
      std::istringstream h(text);
      double a = 0, b = 0;
      std::string w1, w2;
      h >> a;
      if (text.find("xlo xhi") != std::string::npos) {
        h >> b;
        d.xlo = a, d.xhi = b, have_x = true;
      } else if (text.find("ylo yhi") != std::string::npos) {
        h >> b;
        d.ylo = a, d.yhi = b, have_y = true;
      } else if (text.find("atoms") != std::string::npos) {
        natoms = static_cast<long>(a);
      }
      continue;
    }
    if (section == Section::kAtoms) {
      const auto v = numbers(path, line, text, 10, "Atoms");
      ParticleStore::Record r;
      r.id = static_cast<ParticleId>(v[0]);
      const int type = static_cast<int>(v[1]);
      if (!(v[2] > 0)) fail(path, line, fmt::format("diameter {} must be positive", v[2]));
      if (!(v[3] > 0)) fail(path, line, fmt::format("density {} must be positive", v[3]));
      r.radius = 0.5 * v[2];
      r.density = v[3];
      r.x = v[4];
      r.y = v[5];
      r.frozen = type == frozen_type;
      if (r.id < 1) fail(path, line, fmt::format("atom id {} must be positive", r.id));
      if (!where.emplace(r.id, d.atoms.size()).second)
        fail(path, line, fmt::format("atom id {} appears twice", r.id));
      d.atoms.push_back(r);
      d.types.push_back(type);
    } else if (section == Section::kVelocities) {
      const auto v = numbers(path, line, text, 7, "Velocities");
      const auto it = where.find(static_cast<ParticleId>(v[0]));
      if (it == where.end())
        fail(path, line, fmt::format("velocity for unknown atom id {}", v[0]));
      auto& r = d.atoms[it->second];
      r.vx = v[1];
      r.vy = v[2];
      r.omega = v[6];
      ++velocities;
    }
  }
  if (!have_x || !have_y) fail(path, line, "missing 'xlo xhi' or 'ylo yhi' header line");
  if (natoms < 0) fail(path, line, "missing 'N atoms' header line");
  if (static_cast<long>(d.atoms.size()) != natoms)
    fail(path, line,
         fmt::format("header says {} atoms but the Atoms section has {}", natoms, d.atoms.size()));
  if (velocities != 0 && velocities != d.atoms.size())
    fail(path, line, fmt::format("Velocities section has {} rows for {} atoms", velocities,
                                 d.atoms.size()));
  return d;
}

void write_lammps_data(const std::string& path, const ParticleStore& s, double xlo, double xhi,
                       double ylo, double yhi, int frozen_type, const std::string& title) {
  std::vector<Index> by_id(s.size());
  std::iota(by_id.begin(), by_id.end(), Index{0});
  std::sort(by_id.begin(), by_id.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "{}\n\n{} atoms\n{} atom types\n\n{:.17g} {:.17g} xlo xhi\n"
                      "{:.17g} {:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n",
                 title, s.size(), std::max(frozen_type, 1), xlo, xhi, ylo, yhi);
  for (Index i : by_id) {
    const double density = s.mass[i] / sphere_mass(s.radius[i], 1.0);
    fmt::format_to(out, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} 0 0 0 0\n", s.id[i],
                   s.frozen[i] ? frozen_type : 1, 2.0 * s.radius[i], density, s.x[i], s.y[i]);
  }
  fmt::format_to(out, "\nVelocities\n\n");
  for (Index i : by_id)
    fmt::format_to(out, "{} {:.17g} {:.17g} 0 0 0 {:.17g}\n", s.id[i], s.vx[i], s.vy[i], s.omega[i]);
  write_file_atomically(path, std::string_view(b.data(), b.size()));
}

std::vector<DumpFrame> read_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open dump file", path));
  std::vector<DumpFrame> frames;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (raw.rfind("ITEM: TIMESTEP", 0) == 0) {
      frames.emplace_back();
      std::getline(in, raw);
      ++line;
      frames.back().step = std::stoll(raw);
    } else if (raw.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      std::getline(in, raw);
      ++line;
      const long n = std::stol(raw);
      // Box bounds: header + 3 lines, then the ATOMS header.
      for (int k = 0; k < 5; ++k) {
        std::getline(in, raw);
        ++line;
      }
      if (raw.find("id x y vx vy omegaz") == std::string::npos)
        fail(path, line, "dump columns must be 'id x y vx vy omegaz'");
      for (long a = 0; a < n; ++a) {
        if (!std::getline(in, raw)) fail(path, line, "dump frame ends early");
        ++line;
        std::istringstream s(raw);
        ParticleId id;
        std::array<double, 5> v{};
        if (!(s >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4]))
          fail(path, line, "malformed dump row");
        frames.back().atoms[id] = v;
      }
    }
  }
  return frames;
}

void write_lammps_dump_frame(std::ostream& out, const ParticleStore& s, Step step, double xlo,
                             double xhi, double ylo, double yhi, bool include_frozen) {
  std::vector<Index> sel;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (include_frozen || !s.frozen[i]) sel.push_back(static_cast<Index>(i));
  std::sort(sel.begin(), sel.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf),
                 "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff pp\n"
                 "{:.16e} {:.16e}\n{:.16e} {:.16e}\n-5.0000000000000000e-01 5.0000000000000000e-01\n"
                 "ITEM: ATOMS id x y vx vy omegaz\n",
                 step, sel.size(), xlo, xhi, ylo, yhi);
  for (Index i : sel)
    fmt::format_to(std::back_inserter(buf), "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", s.id[i],
                   s.x[i], s.y[i], s.vx[i], s.vy[i], s.omega[i]);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

}  // namespace silodem
