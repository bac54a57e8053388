#include "scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <numeric>

#include <fmt/format.h>

#include "counter_rng.hpp"
#include "lammps_io.hpp"

namespace silodem {

namespace {

/// 2-D random close packing fraction of the settled grains (used to size the fill).
constexpr double kSettledPacking = 0.82;
/// Gap kept between a fill grain and the walls or the floor, in mean diameters.
constexpr double kClearance = 0.01;
/// Placement attempts per grain before random sequential placement gives up.
constexpr std::uint64_t kMaxAttempts = 100000;

/// Mean of d^2 for diameters uniform in [d (1 - p), d (1 + p)].
double mean_diameter_sq(const GrainConfig& g) {
  return g.diameter * g.diameter * (1.0 + g.polydispersity * g.polydispersity / 3.0);
}

/// Lowest y a grain's bottom may have at the start of the fill.
double fill_base(const Config& c) {
  return c.silo.floor_y + 0.5 * c.floor.particle_diameter + kClearance * c.grains.diameter;
}

/// Uniform 2-D bins of the grains placed so far, for the overlap test of the next candidate.
class PlacementBins {
 public:
  PlacementBins(double x_lo, double y_lo, double width, double height, double cell)
      : x_lo_(x_lo), y_lo_(y_lo), cell_(cell),
        nx_(std::max(1, static_cast<int>(std::ceil(width / cell)))),
        ny_(std::max(1, static_cast<int>(std::ceil(height / cell)))),
        bins_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_)) {}

  /// True if a disc (x, y, r) touches or overlaps a placed one (cell >= any r + r_j).
  bool hits(const std::vector<ParticleStore::Record>& placed, double x, double y, double r) const {
    const int cx = bin_x(x), cy = bin_y(y);
    for (int by = std::max(0, cy - 1); by <= std::min(ny_ - 1, cy + 1); ++by)
      for (int bx = std::max(0, cx - 1); bx <= std::min(nx_ - 1, cx + 1); ++bx)
        for (std::size_t k : bins_[static_cast<std::size_t>(by) * nx_ + bx]) {
          const auto& q = placed[k];
          const double dx = q.x - x, dy = q.y - y, s = q.radius + r;
          if (dx * dx + dy * dy <= s * s) return true;
        }
    return false;
  }
  void insert(std::size_t k, double x, double y) {
    bins_[static_cast<std::size_t>(bin_y(y)) * nx_ + bin_x(x)].push_back(k);
  }

 private:
  int bin_x(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - x_lo_) / cell_)), 0, nx_ - 1);
  }
  int bin_y(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - y_lo_) / cell_)), 0, ny_ - 1);
  }

  double x_lo_, y_lo_, cell_;
  int nx_, ny_;
  std::vector<std::vector<std::size_t>> bins_;
};

/// Store of the records, in the given order.
ParticleStore store_of(const std::vector<ParticleStore::Record>& a,
                       const std::vector<ParticleStore::Record>& b) {
  ParticleStore s;
  s.reserve(a.size() + b.size());
  for (const auto& r : a) s.add(r);
  for (const auto& r : b) s.add(r);
  return s;
}

/// The store in id order with every contact history, force and exit flag cleared (as a data
/// file would give it; permuted, not rebuilt, so masses keep their bits).
ParticleStore canonical(ParticleStore s) {
  std::vector<Index> perm(s.size());
  std::iota(perm.begin(), perm.end(), Index{0});
  std::sort(perm.begin(), perm.end(), [&](Index a, Index b) { return s.id[a] < s.id[b]; });
  s.reorder(perm);
  for (auto* v : {&s.fx, &s.fy, &s.torque, &s.wall_sx, &s.wall_sy, &s.floor_sx, &s.floor_sy})
    std::fill(v->begin(), v->end(), 0.0);
  std::fill(s.exited.begin(), s.exited.end(), 0);
  s.x_build = s.x;
  s.y_build = s.y;
  return s;
}

InitialState from_lammps_data(const Config& c) {
  const LammpsData d = read_lammps_data(data_file_path(c), c.initial.frozen_type);
  InitialState st;
  st.store.reserve(d.atoms.size());
  for (const auto& a : d.atoms) st.store.add(a);
  st.store = canonical(std::move(st.store));
  st.domain = {d.xlo, d.xhi, d.ylo, d.yhi};
  const std::size_t frozen = st.store.size() - st.store.mobile_count();
  // Two floors at once (frozen particles and the analytic plane) is never what was meant.
  if (frozen > 0 && c.floor.enabled && c.floor.model == FloorModel::kAnalytic)
    throw ConfigError(fmt::format(
        "floor.model = \"analytic\": {} holds {} frozen particles (type {}), a particle floor; "
        "use floor.model = \"particles\" with this file, or a data file without frozen particles",
        data_file_path(c), frozen, c.initial.frozen_type));
  return st;
}

void require_floor(const Config& c) {
  if (!c.floor.enabled)
    throw ConfigError(
        "floor.enabled = false: initial.source = \"sedimentation\" needs a floor to settle on; "
        "set floor.enabled = true or use initial.source = \"lammps_data\"");
}

InitialState from_sedimentation(const Config& c, const SettleProgress& progress) {
  require_floor(c);
  const bool particle_floor = c.floor.model == FloorModel::kParticles;
  const std::vector<ParticleStore::Record> grains = make_fill(c);
  const ParticleId first_floor_id = static_cast<ParticleId>(grains.size()) + 1;
  const std::vector<ParticleStore::Record> floor =
      particle_floor ? make_floor(c, true, first_floor_id) : std::vector<ParticleStore::Record>{};
  const std::vector<ParticleStore::Record> open_floor =
      particle_floor ? make_floor(c, false, first_floor_id) : std::vector<ParticleStore::Record>{};

  // Plugs: the floor particles in the orifice gaps (ids present only in the plugged floor).
  std::vector<std::uint8_t> is_plug(static_cast<std::size_t>(first_floor_id) + floor.size(), 0);
  for (const auto& r : floor) is_plug[r.id] = 1;
  for (const auto& r : open_floor) is_plug[r.id] = 0;

  // Settling: orifices closed, no recirculation, initial.settle_dt.
  const Domain run_domain = scene_domain(c);
  const double column = fill_column_height(c);
  Domain settle_domain = run_domain;
  settle_domain.y_hi = std::max(run_domain.y_hi, fill_base(c) + column + 2.0 * c.grains.diameter);
  SimParams sp = sim_params(c, settle_domain);
  sp.contact.dt = c.initial.settle_dt > 0 ? c.initial.settle_dt : c.contact.dt;
  sp.recirculation.enabled = false;
  if (!particle_floor) sp.scene.orifices.clear();  // analytic floor: closed = no openings

  SettleReport rep;
  rep.ran = true;
  rep.dt = sp.contact.dt;
  rep.grains = grains.size();
  rep.column_height = column;
  Simulation sim(sp, store_of(grains, floor));
  sim.setup();
  const Step check = std::max<Step>(1, std::llround(c.initial.settle_check_every / rep.dt));
  const Step limit = std::max<Step>(1, std::llround(c.initial.settle_time_limit / rep.dt));
  while (sim.step_count() < limit) {
    const Step until = std::min(limit, sim.step_count() + check);
    sim.advance(until - sim.step_count(), [&] {
      rep.exits += static_cast<long>(sim.exits().size());
      return true;
    });
    rep.steps = sim.step_count();
    rep.time = sim.time();
    rep.ke_per_grain = sim.kinetic_energy_per_grain();
    rep.settled = rep.ke_per_grain < c.initial.ke_threshold;
    if (progress) progress(rep);
    if (rep.exits > 0)
      throw SettleError(fmt::format(
          "sedimentation: {} grain(s) leaked through the plugged orifices by t = {:.4g} tau; "
          "check floor.particle_diameter and the orifice widths",
          rep.exits, rep.time));
    if (rep.settled) break;
  }
  if (!rep.settled)
    throw SettleError(fmt::format(
        "sedimentation did not settle within initial.settle_time_limit = {:g} tau: kinetic "
        "energy per grain is {:.3e} m g d after {:.4g} tau ({} steps at dt {:g}), above "
        "initial.ke_threshold = {:g}; raise initial.settle_time_limit or initial.ke_threshold "
        "(or change initial.settle_dt, initial.settle_check_every, initial.packing_fraction)",
        c.initial.settle_time_limit, rep.ke_per_grain, rep.time, rep.steps, rep.dt,
        c.initial.ke_threshold));

  // Open both orifices at once.
  if (particle_floor) {
    const ParticleStore& s = sim.store();
    std::vector<std::uint8_t> drop(s.size(), 0);
    for (std::size_t i = 0; i < s.size(); ++i)
      drop[i] = s.frozen[i] && is_plug[static_cast<std::size_t>(s.id[i])];
    rep.plugs = static_cast<std::size_t>(std::count(drop.begin(), drop.end(), 1));
    sim.remove_particles(drop);
  }
  InitialState st;
  st.store = canonical(sim.store());
  st.domain = run_domain;
  rep.floor = st.store.size() - st.store.mobile_count();
  st.settle = rep;
  return st;
}

}  // namespace

SimParams sim_params(const Config& c, const Domain& d) {
  SimParams p;
  p.contact = c.contact;
  p.scene = c.scene();
  p.neighbor = c.neighbor;
  p.domain = d;
  p.recirculation = c.recirculation;
  return p;
}

Domain scene_domain(const Config& c) {
  Domain d;
  d.x_lo = 0.0;
  d.x_hi = c.silo.width;
  d.y_lo = c.silo.floor_y - c.recirculation.depth - 3.0;
  d.y_hi = c.silo.floor_y + c.silo.fill_height + c.recirculation.lift + 10.0;
  return d;
}

std::vector<ParticleStore::Record> make_floor(const Config& c, bool plugged, ParticleId first_id) {
  const double spacing = c.floor.particle_diameter;
  const std::vector<Orifice> orifices = c.orifices();
  std::vector<ParticleStore::Record> out;
  ParticleId id = first_id;
  for (long k = 0;; ++k) {
    // As LAMMPS's `lattice sq`: x computed as k * spacing (not by repeated addition).
    const double x = static_cast<double>(k) * spacing;
    if (!(x < c.silo.width)) break;
    const ParticleId this_id = id++;
    if (!plugged &&
        std::any_of(orifices.begin(), orifices.end(),
                    [x](const Orifice& o) { return std::abs(x - o.centre) <= 0.5 * o.width; }))
      continue;
    ParticleStore::Record r;
    r.id = this_id;
    r.x = x;
    r.y = c.silo.floor_y;
    r.radius = 0.5 * spacing;
    r.density = c.grains.density;
    r.frozen = true;
    out.push_back(r);
  }
  return out;
}

std::size_t fill_grain_count(const Config& c) {
  const double area = 0.25 * std::numbers::pi * mean_diameter_sq(c.grains);
  return static_cast<std::size_t>(
      std::llround(kSettledPacking * c.silo.width * c.silo.fill_height / area));
}

double fill_column_height(const Config& c) {
  // The centres of the grains cover the column less a largest diameter each way.
  const double area = 0.25 * std::numbers::pi * mean_diameter_sq(c.grains);
  const double d_max = c.grains.diameter * (1.0 + c.grains.polydispersity);
  const double free_width = c.silo.width - d_max - 2.0 * kClearance * c.grains.diameter;
  const double h = static_cast<double>(fill_grain_count(c)) * area /
                   (c.initial.packing_fraction * std::max(free_width, d_max));
  return h + d_max;
}

std::vector<ParticleStore::Record> make_fill(const Config& c) {
  const GrainConfig& g = c.grains;
  const std::size_t n = fill_grain_count(c);
  const double d_min = g.diameter * (1.0 - g.polydispersity);
  const double d_span = 2.0 * g.diameter * g.polydispersity;
  const double r_max = 0.5 * g.diameter * (1.0 + g.polydispersity);
  const double clear = kClearance * g.diameter;
  const double width = c.silo.width;
  const double base = fill_base(c);
  const double height = fill_column_height(c);
  if (!(width > 2.0 * (r_max + clear)))
    throw ConfigError(fmt::format(
        "silo.width = {:g} is too narrow for grains of diameter up to {:g} (grains.diameter, "
        "grains.polydispersity)",
        width, 2.0 * r_max));
  const CounterRng diam(c.seed, RngStream::kFillDiameter);
  const CounterRng pos(c.seed, RngStream::kFillPosition);
  PlacementBins bins(0.0, base, width, height, 2.0 * r_max);
  std::vector<ParticleStore::Record> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    ParticleStore::Record r;
    r.id = static_cast<ParticleId>(k) + 1;
    r.radius = 0.5 * (d_min + d_span * diam.uniform(static_cast<std::uint64_t>(r.id)));
    r.density = g.density;
    const double x_lo = r.radius + clear, x_hi = width - r.radius - clear;
    const double y_lo = base + r.radius, y_hi = base + height - r.radius;
    bool placed = false;
    for (std::uint64_t a = 0; a < kMaxAttempts && !placed; ++a) {
      const auto u = pos.uniform4(static_cast<std::uint64_t>(r.id), a);
      // u in (0, 1]; the clearance keeps x_hi and y_hi off the walls and the top.
      r.x = x_lo + (x_hi - x_lo) * u[0];
      r.y = y_lo + (y_hi - y_lo) * u[1];
      if (!bins.hits(out, r.x, r.y, r.radius)) placed = true;
    }
    if (!placed)
      throw ConfigError(fmt::format(
          "sedimentation fill: no room for grain {} of {} after {} attempts at "
          "initial.packing_fraction = {:g}; lower it (random sequential placement jams near 0.55)",
          r.id, n, kMaxAttempts, c.initial.packing_fraction));
    bins.insert(out.size(), r.x, r.y);
    out.push_back(r);
  }
  return out;
}

void check_sedimentation(const Config& c) {
  require_floor(c);
  make_fill(c);
}

std::string data_file_path(const Config& c) {
  namespace fs = std::filesystem;
  const fs::path p(c.initial.data_file);
  if (p.is_absolute() || c.source_path.empty()) return p.string();
  return (fs::path(c.source_path).parent_path() / p).lexically_normal().string();
}

InitialState make_initial_state(const Config& c, const SettleProgress& progress) {
  if (c.initial.source == InitialSource::kLammpsData) return from_lammps_data(c);
  return from_sedimentation(c, progress);
}

}  // namespace silodem
