#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include <omp.h>

#include <fmt/format.h>

#include "integrator.hpp"
#include "pair_forces.hpp"
#include "team_gather.hpp"
#include "team_loop.hpp"
#include "thread_blocks.hpp"
#include "wall_clock.hpp"

namespace silodem {

namespace {

double max_radius(const ParticleStore& s) {
  double r = 0.0;
  for (double v : s.radius) r = std::max(r, v);
  return r;
}

}  // namespace

Simulation::Simulation(const SimParams& params, ParticleStore store)
    : params_(params), store_(std::move(store)) {
  const Domain& d = params_.domain;
  // Cells hold every pair within the listing cutoff 2 R_max + skin of neighbouring cells.
  const double cutoff = 2.0 * std::max(max_radius(store_), 0.5) + params_.neighbor.skin;
  grid_ = CellGrid::make(d.x_lo, d.x_hi, d.y_lo, d.y_hi, cutoff, params_.neighbor.block_w,
                         params_.neighbor.block_h);
  marks_.resize(grid_.num_blocks());
}

void Simulation::rebuild() { rebuild_from({}); }

void Simulation::rebuild_from(std::span<const Index> prior_index) {
  const auto t0 = std::chrono::steady_clock::now();
  next_drift_known_ = false;
  cells_.build(grid_, store_.x, store_.y, parallel_step());
  if (cells_.has_nonfinite) {
    for (std::size_t i = 0; i < store_.size(); ++i)
      if (!std::isfinite(store_.x[i]) || !std::isfinite(store_.y[i]))
        throw std::runtime_error(fmt::format(
            "simulation became unstable at step {}: particle id {} has position ({}, {}); "
            "reduce contact.dt or check the contact parameters",
            step_, store_.id[i], store_.x[i], store_.y[i]));
  }
  // The old list only carries the history over; the new one is allocated at its own size
  // (reusing the old list's arrays let them grow to twice their size, and keeping both held
  // twice the list's memory between builds).
  const NeighborList old_list = std::exchange(list_, NeighborList{});
  candidates_ = NeighborList{};
  std::vector<Index> old_index(store_.size());
  if (params_.neighbor.resort != ResortPolicy::kNever) {
    // Re-sort: storage order becomes cell order, the identity for the list build.
    store_.reorder(cells_.order, parallel_step());
    old_index = cells_.order;
    std::iota(cells_.order.begin(), cells_.order.end(), Index{0});
  } else {
    std::iota(old_index.begin(), old_index.end(), Index{0});
  }
  // Indices the particles had when the old list was built (before a removal, say).
  if (!prior_index.empty())
    for (Index& o : old_index) o = prior_index[o];
  // The near list holds every history: the candidates take theirs from it.
  candidates_.build(grid_, cells_, store_, params_.neighbor.skin, old_list, old_index,
                    parallel_step());
  filter_near_list(NeighborList::FilterFrom::kBuild);
  store_.x_build = store_.x;
  store_.y_build = store_.y;
  collect_flat_wall_candidates();
  ++rebuilds_;
  rebuild_seconds_ += seconds_since(t0);
}

void Simulation::filter_near_list(NeighborList::FilterFrom from) {
  const auto t0 = std::chrono::steady_clock::now();
  run_team(parallel_step(), [&] { filter_near_list_team(from, {}); });
  near_list_filtered(from, t0);
}

void Simulation::near_list_filtered(NeighborList::FilterFrom from,
                                    std::chrono::steady_clock::time_point started) {
  near_moved_ = 0.0;
  if (from != NeighborList::FilterFrom::kRefilter) return;
  ++refilters_;
  refilter_seconds_ += seconds_since(started);
}

void Simulation::filter_near_list_team(NeighborList::FilterFrom from,
                                       std::span<const double> shares) {
  const double near = params_.neighbor.near_skin;
  const double reach = near > 0.0 ? near : std::numeric_limits<double>::infinity();
  // The blocks this thread sweeps (after a build, as the fresh candidates' work splits).
  const NeighborList& work = from == NeighborList::FilterFrom::kBuild ? candidates_ : list_;
  const BlockRun run =
      thread_block_run(work, omp_get_thread_num(), omp_get_num_threads(), shares);
  list_.filter_team(candidates_, store_, reach, from, run.first, run.last);
}

void Simulation::refilter() { filter_near_list(NeighborList::FilterFrom::kRefilter); }

void Simulation::collect_flat_wall_candidates() {
  // A grain farther than the skin from a flat wall cannot reach it before the next build
  // (nothing moves more than skin/2 in between); its wall history is then zero.
  const SceneGeometry& sc = params_.scene;
  const double skin = params_.neighbor.skin;
  const bool analytic = sc.floor && sc.floor_model == FloorModel::kAnalytic;
  const double ys = sc.floor_surface();
  wall_candidates_.clear();
  floor_candidates_.clear();
  for (std::size_t i = 0; i < store_.size(); ++i) {
    if (store_.frozen[i]) continue;
    const double x = store_.x[i], R = store_.radius[i];
    if (sc.walls && (x - R <= skin || sc.width - x - R <= skin))
      wall_candidates_.push_back(static_cast<Index>(i));
    else
      store_.wall_sx[i] = store_.wall_sy[i] = 0.0;
    if (analytic && std::abs(store_.y[i] - ys) <= R + skin)
      floor_candidates_.push_back(static_cast<Index>(i));
    else
      store_.floor_sx[i] = store_.floor_sy[i] = 0.0;
  }
}

void Simulation::forces_team(bool update_history) {
  const HookeParams& p = params_.contact;
  accumulate_pair_forces(store_, list_, p, update_history);
  flat_wall_forces(store_, params_.scene, p, wall_candidates_, floor_candidates_, update_history);
}

void Simulation::evaluate_forces(bool update_history) {
  run_team(parallel_step(), [&] { forces_team(update_history); });
}

void Simulation::finish_kick() const {
  if (drifted_ahead_)
    throw std::logic_error(
        "the state was read between two steps after the first had applied the second's "
        "kick-drift ahead (Simulation::run_fused: the StateReads said nobody would read it)");
  if (!kick_pending_) return;
  run_team(parallel_step(), [&] { second_kick(store_, params_.contact.dt); });
  kick_pending_ = false;
}

bool Simulation::parallel_step() const {
  return static_cast<std::int64_t>(store_.size()) >= params_.neighbor.parallel_min_particles;
}

double Simulation::gravity() const {
  return params_.scene.gravity ? params_.scene.g : 0.0;
}

void Simulation::setup() {
  finish_kick();
  rebuild();
  const double g = gravity();
  for (std::size_t i = 0; i < store_.size(); ++i) {
    store_.fx[i] = 0.0;
    store_.fy[i] = store_.inv_mass[i] != 0.0 ? -(store_.mass[i] * g) : 0.0;
    store_.torque[i] = 0.0;
  }
  evaluate_forces(false);
}

void Simulation::restore(Step step, const std::vector<std::array<ParticleId, 2>>& pairs,
                         const std::vector<std::array<double, 2>>& history) {
  kick_pending_ = false;
  step_ = step;
  // The list is a function of the build positions and the storage order: rebuild it there.
  const StaggeredVector<double> x_now = store_.x, y_now = store_.y;
  store_.x = store_.x_build;
  store_.y = store_.y_build;
  const ResortPolicy policy = params_.neighbor.resort;
  params_.neighbor.resort = ResortPolicy::kNever;
  list_ = NeighborList{};
  rebuild();
  params_.neighbor.resort = policy;
  store_.x = x_now;
  store_.y = y_now;
  // History by pair identity, into the candidates; the near list is then filtered at the
  // current positions (which entries it holds does not change a result).
  NeighborList& cand = candidates_;
  const std::vector<Index> idx = store_.index_of_id();
  const std::vector<Index> row = cand.row_of_particle(store_.size());
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const auto [a, b] = pairs[q];
    const Index i = (a >= 0 && a < static_cast<ParticleId>(idx.size())) ? idx[a] : -1;
    const Index j = (b >= 0 && b < static_cast<ParticleId>(idx.size())) ? idx[b] : -1;
    bool found = false;
    if (i >= 0 && j >= 0)
      for (Index k = cand.row_begin[row[i]]; k < cand.row_begin[row[i] + 1]; ++k)
        if (cand.partner[k] == j) {
          cand.hist_x[k] = history[q][0];
          cand.hist_y[k] = history[q][1];
          found = true;
        }
    if (!found)
      throw std::runtime_error(fmt::format(
          "checkpoint is inconsistent: contact history for pair ({}, {}) has no listed pair", a,
          b));
  }
  filter_near_list(NeighborList::FilterFrom::kBuild);
}

bool Simulation::can_fuse() const {
  // The sweep's order knows only the full-height columns' dependencies (block b writes b
  // and b + 1); shorter blocks (6 colours) run phase by phase. A re-sort every step
  // rebuilds every step.
  const bool every_step = params_.neighbor.resort == ResortPolicy::kEveryStep;
  return params_.neighbor.fused_step && !every_step && grid_.nby == 1 &&
         list_.rows_in_storage_order && list_.num_rows() == store_.size();
}

void Simulation::predict_next_drift_team(const WatchLines& lines) {
  // Forces complete on every thread's particles first.
  team_barrier();
  const int t = omp_get_thread_num(), nt = omp_get_num_threads();
  const auto [lo, hi] = thread_particle_share(list_, store_.size(), t, nt);
  const DriftReport next = reduce_report_team(
      predict_kick_drift(store_, params_.contact.dt, gravity(), lines, lo, hi));
  if (t == 0) next_drift_ = next;
}

DriftReport Simulation::fused_sweep_team(bool pending, bool drifted, bool ahead,
                                         const WatchLines& lines, std::span<const double> shares) {
  const HookeParams& p = params_.contact;
  const double g = gravity();
  const int nblocks = static_cast<int>(list_.block_row_begin.size()) - 1;
  const int t = omp_get_thread_num();
  const BlockRun run = thread_block_run(list_, t, omp_get_num_threads(), shares);
  const auto start = std::chrono::steady_clock::now();
  DriftReport next;
  // Blocks [b0, b1) hold the particles [block_row_begin[b0], block_row_begin[b1]).
  const auto particles = [&](int b0, int b1) {
    return std::pair<long, long>(list_.block_row_begin[b0], list_.block_row_begin[b1]);
  };
  const auto drift = [&](int b0, int b1) {
    if (drifted) return;
    const auto [lo, hi] = particles(b0, b1);
    kick_drift_particles(store_, p.dt, g, lines, pending, lo, hi);
  };
  const auto pairs = [&](int b) { block_pair_forces(store_, list_, p, b, true); };
  const auto finish = [&](int b0, int b1) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const std::pair<long, long> range = particles(b0, b1);
    const long lo = range.first, hi = range.second;
    // The blocks' wall and floor candidates (the lists are in storage order).
    const auto within = [&](const std::vector<Index>& c) {
      const auto first = std::lower_bound(c.begin(), c.end(), lo);
      return std::span<const Index>(first, std::lower_bound(first, c.end(), hi));
    };
    flat_wall_forces_serial(store_, params_.scene, p, within(wall_candidates_),
                            within(floor_candidates_), true);
    // The blocks' particles are read by no later block of this sweep (their forces are
    // complete): the next step's kick-drift can move them now, while they are in cache.
    next = merge_reports(next, ahead ? kick_drift_ahead(store_, p.dt, g, lines, lo, hi)
                                     : predict_kick_drift(store_, p.dt, g, lines, lo, hi));
  };
  // Each thread sweeps its run upwards and downwards in turn, starting where the sweep
  // before ended, on the blocks still in its cache (the same bits either way).
  sweep_run(nblocks, run, marks_, sweep_epoch_, drift, pairs, finish,
            sweep_epoch_ % 2 == 1 ? SweepDirection::kDown : SweepDirection::kUp);
  // The sweep's own time, before the closing wait: what this thread's share cost it.
  balance_.record(t, run_work(list_, run), seconds_since(start));
  return next;
}

bool Simulation::must_rebuild(const DriftReport& r) const {
  const double half_skin = 0.5 * params_.neighbor.skin;
  return params_.neighbor.resort == ResortPolicy::kEveryStep || r.nonfinite > 0 ||
         r.max_disp_sq > half_skin * half_skin;
}

bool Simulation::must_refilter(const DriftReport& r) const {
  const double near = params_.neighbor.near_skin;
  if (!(near > 0.0)) return false;
  // Two grains come closer by at most twice the largest move of either; the margin covers
  // the rounding of the sums (written to be true for a NaN).
  const double moved = near_moved_ + std::sqrt(r.max_move_sq);
  return !(2.0 * moved < 0.999 * near);
}

bool Simulation::next_step_fuses() const {
  // The report this step's kick-drift will give is known (the same bits) and needs no
  // rebuild: the whole step is one sweep over the blocks.
  return can_fuse() && next_drift_known_ && !must_rebuild(next_drift_) &&
         !must_refilter(next_drift_);
}

DriftReport Simulation::begin_fused_step() {
  ++sweep_epoch_;
  ++fused_steps_;
  return next_drift_;
}

bool Simulation::may_drift_ahead(const DriftReport& drift, const StateReads& reads) const {
  return reads && !reads(step_ + 1) && !crossed_a_line(drift);
}

void Simulation::end_fused_step(const DriftReport& drift) {
  // The sweep predicted the next step's report (or applied that kick-drift, with this
  // step's second half-kick).
  next_drift_known_ = true;
  kick_pending_ = !drifted_ahead_;
  near_moved_ += std::sqrt(drift.max_move_sq);
  ++step_;
  detect_exits_and_recirculate(drift);
}

bool Simulation::refilter_due() const {
  // Filtered at the current positions, the near list covers the next step's move too (the
  // bound then starts from it): the next step can still run as one sweep.
  return next_drift_known_ && !must_rebuild(next_drift_) && must_refilter(next_drift_);
}

void Simulation::refilter_between_steps() {
  if (refilter_due()) refilter();
}

Step Simulation::run_fused(Step max_steps, const std::function<bool()>& between,
                           const StateReads& reads) {
  if (max_steps <= 0) return 0;
  refilter_between_steps();
  if (!next_step_fuses()) return 0;
  const WatchLines lines = watch_lines();
  Step done = 0;
  // Written by thread 0 in the gather's body, read by all after it (TeamGather).
  bool more = true, refilter_now = false;
  std::chrono::steady_clock::time_point refilter_start;
  bool pending = kick_pending_, drifted = false, ahead = false;
  DriftReport drift;
  // Thread 0, with the team stopped: the flags of the step about to run.
  const auto begin_step = [&] {
    // between() may have completed the deferred half-kick (reading the state).
    pending = kick_pending_;
    drifted = std::exchange(drifted_ahead_, false);
    drift = begin_fused_step();
    // Never past the last step: the state is whole on return.
    ahead = done + 1 < max_steps && may_drift_ahead(drift, reads);
  };
  begin_step();
  const bool parallel = parallel_step();
  const std::vector<double>& shares = balance_.shares(parallel ? omp_get_max_threads() : 1);
  // Thread 0, once the team has met: the next fused step, if there is one.
  const auto begin_next = [&] {
    more = more && next_step_fuses();
    if (more) begin_step();
  };
  run_team(parallel, [&] {
    while (more) {
      const DriftReport mine = fused_sweep_team(pending, drifted, ahead, lines, shares);
      TeamGather<DriftReport>::run(mine, merge_reports, [&](const DriftReport& next) {
        next_drift_ = next;
        drifted_ahead_ = ahead;
        drifts_ahead_ += ahead ? 1 : 0;
        balance_.update();
        end_fused_step(drift);
        ++done;
        more = between() && done < max_steps;
        refilter_now = more && refilter_due();
        if (refilter_now) refilter_start = std::chrono::steady_clock::now();
        if (!refilter_now) begin_next();
      });
      if (!refilter_now) continue;
      // The whole team refilters, each thread the blocks it sweeps.
      filter_near_list_team(NeighborList::FilterFrom::kRefilter, shares);
      TeamGather<DriftReport>::run({}, merge_reports, [&](const DriftReport&) {
        near_list_filtered(NeighborList::FilterFrom::kRefilter, refilter_start);
        begin_next();
      });
    }
  });
  // Left half a step on (stopped there, or the next step needs a rebuild): that step is
  // taken now, as the caller would have to before reading the state.
  if (drifted_ahead_) {
    step();
    ++done;
    between();
  }
  return done;
}

Step Simulation::advance(Step n, const std::function<bool()>& after_step, const StateReads& reads) {
  Step done = 0;
  bool go = true;
  // Once stopped, stopped: the step run_fused may take after a stop is called for too.
  const std::function<bool()> record = [&] {
    const bool more = after_step();
    return go = go && more;
  };
  const Step last = step_ + n;
  // The state after the last step is whole, whoever reads it.
  const StateReads reads_or_last = [&](Step s) { return s >= last || reads(s); };
  while (go && done < n) {
    const Step fused = run_fused(n - done, record, reads ? reads_or_last : StateReads{});
    done += fused;
    if (fused == 0) {
      step();
      ++done;
      record();
    }
  }
  return done;
}

void Simulation::step() {
  // A step that fuses is a run of one fused step.
  if (run_fused(1, [] { return true; }) == 1) return;
  const bool pending = kick_pending_;
  // The last step applied this one's kick-drift ahead: its report is known.
  const bool drifted = std::exchange(drifted_ahead_, false);
  const WatchLines lines = watch_lines();
  // Phase by phase, in one parallel region. A step that must rebuild the list leaves the
  // region after the kick-drift, so that the rebuild runs on the whole team (a nested
  // region would run it on one thread), and opens a second one.
  const bool fuse = can_fuse();
  const auto forces_then_predict = [&] {
    forces_team(true);
    if (fuse) predict_next_drift_team(lines);
  };
  DriftReport drift;
  run_team(parallel_step(), [&] {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    // The particles of this thread's pair blocks: they stay in its cache between phases.
    const DriftReport mine =
        drifted ? next_drift_
                : kick_drift_team(store_, params_.contact.dt, gravity(), lines, pending,
                                  thread_particle_share(list_, store_.size(), t, nt));
    if (t == 0) drift = mine;
    // Every thread has the same report, so all leave together or none does.
    if (must_rebuild(mine) || must_refilter(mine)) return;
    forces_then_predict();
  });
  if (must_rebuild(drift)) {
    rebuild();
    run_team(parallel_step(), forces_then_predict);
  } else if (must_refilter(drift)) {
    refilter();
    run_team(parallel_step(), forces_then_predict);
  } else {
    near_moved_ += std::sqrt(drift.max_move_sq);
  }
  // When this step could have been fused, it predicted the next step's report.
  next_drift_known_ = fuse;
  kick_pending_ = true;
  ++step_;
  detect_exits_and_recirculate(drift);
}

WatchLines Simulation::watch_lines() const {
  const SceneGeometry& sc = params_.scene;
  const double removal_y = params_.recirculation.enabled ? sc.floor_y - params_.recirculation.depth
                                                         : lost_below_y();
  return {sc.floor_y, removal_y};
}

double Simulation::lost_below_y() const { return params_.domain.y_lo - 2.0; }

void Simulation::detect_exits_and_recirculate(const DriftReport& drift) {
  exits_.clear();
  const SceneGeometry& sc = params_.scene;
  // The scans below visit every particle: only when the drift saw a grain cross a line.
  if (drift.new_exits > 0) {
    for (std::size_t i = 0; i < store_.size(); ++i) {
      if (store_.frozen[i] || store_.exited[i] || !(store_.y[i] < sc.floor_y)) continue;
      const int k = sc.orifice_at(store_.x[i]);
      if (k < 0) continue;
      store_.exited[i] = 1;
      exits_.push_back({store_.id[i], k, store_.x[i]});
    }
    std::sort(exits_.begin(), exits_.end(),
              [](const ExitEvent& a, const ExitEvent& b) { return a.id < b.id; });
  }
  // Exit marks and moved grains change what the next kick-drift will report.
  if (crossed_a_line(drift)) next_drift_known_ = false;
  if (drift.below_removal == 0) return;
  recirculator_.apply(store_, list_, sc, params_.recirculation);
  // Recirculated grains jumped (the next step rebuilds: they moved beyond half the skin).
  near_moved_ = std::numeric_limits<double>::infinity();
  if (!params_.recirculation.enabled) drop_lost_grains();
}

void Simulation::drop_lost_grains() {
  // Without recirculation, grains that fell out of the grid would pile up in its clamped
  // bottom cells (quadratic list builds): they are taken out of the run.
  const double lost_below = lost_below_y();
  std::vector<std::uint8_t> drop(store_.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (!store_.frozen[i] && store_.y[i] < lost_below) drop[i] = 1, any = true;
  if (!any) return;
  for (std::size_t i = 0; i < store_.size(); ++i)
    if (drop[i]) lost_.push_back(store_.id[i]);
  remove_particles(drop);
}

double Simulation::kinetic_energy_per_grain() const {
  finish_kick();
  double ke = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    if (store_.frozen[i]) continue;
    ke += 0.5 * store_.mass[i] * (store_.vx[i] * store_.vx[i] + store_.vy[i] * store_.vy[i]);
    ++n;
  }
  return n ? ke / static_cast<double>(n) : 0.0;
}

void Simulation::remove_particles(const std::vector<std::uint8_t>& drop) {
  finish_kick();
  // The contact history of the particles that stay is carried over by pair identity.
  std::vector<Index> kept;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (!drop[i]) kept.push_back(static_cast<Index>(i));
  store_.remove_if(drop);
  rebuild_from(kept);
}

}  // namespace silodem
