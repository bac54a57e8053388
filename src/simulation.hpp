#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "block_sweep.hpp"
#include "cell_grid.hpp"
#include "cell_sort.hpp"
#include "hooke_history.hpp"
#include "integrator.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "recirculation.hpp"
#include "scene_geometry.hpp"
#include "thread_balance.hpp"

namespace silodem {

/// When the store is re-sorted by cell.
enum class ResortPolicy { kOnRebuild, kEveryStep, kNever };

/// Neighbour-list and blocking parameters (none depends on the thread count).
struct NeighborParams {
  double skin = 0.2;
  int block_w = 2;  // cells per block along x
  int block_h = 0;  // cells per block along y (0: full-height columns, two colours)
  ResortPolicy resort = ResortPolicy::kOnRebuild;
  // Below this many particles a step runs on one thread: the per-step synchronisation would
  // cost more than it saves. The bits are the same either way (the determinism contract).
  std::int64_t parallel_min_particles = 2048;
  // Whether a step that needs no rebuild runs as one sweep over the blocks (kick-drift, pairs,
  // walls block by block; block_sweep.hpp). The same bits as phase by phase (tested).
  bool fused_step = true;
  // The pair pass tests only the list entries within this distance of touching (the near
  // list, refiltered whenever the grains may have moved near_skin / 2 since); the others
  // cannot touch before then. 0: every entry every step. The same bits either way (tested).
  double near_skin = 0.02;
};

/// Rectangle covered by the cell grid (particles outside are clamped to its edge cells).
struct Domain {
  double x_lo = 0, x_hi = 90, y_lo = 0, y_hi = 135;
};

/// Everything that defines the dynamics.
struct SimParams {
  HookeParams contact;
  SceneGeometry scene;
  NeighborParams neighbor;
  Domain domain;
  RecirculationParams recirculation;
};

/// A grain's centre passing below the floor inside an orifice.
struct ExitEvent {
  ParticleId id;
  int orifice;
  double x;
};

/// The time-stepping engine: one velocity-Verlet step in LAMMPS's order of operations.
class Simulation {
 public:
  Simulation(const SimParams& params, ParticleStore store);

  /// First force evaluation (LAMMPS setup: no history increment). Called once per run.
  void setup();
  /// Restores the stepping state after a checkpoint: lists rebuilt from the build positions.
  void restore(Step step, const std::vector<std::array<ParticleId, 2>>& pairs,
               const std::vector<std::array<double, 2>>& history);
  /// One step.
  void step();
  /// Whether anyone reads or writes the state (store(), mutable_store()) between the step
  /// that ends at step_count() == s and the next. Empty: after every step.
  using StateReads = std::function<bool(Step s)>;
  /// Runs up to max_steps steps, as step() would, in one parallel region for as long as each
  /// next step is a fused one (no rebuild due, nothing changed since the last step's
  /// prediction), calling between() after each step on one thread while the team waits: it
  /// sees the state as after step() and returns false to stop. Returns the steps taken; 0 when
  /// the next step is not a fused one (then call step()). The same bits as step() by step().
  /// After a step that `reads` says nobody looks at, the sweep applies the next step's
  /// kick-drift to each block as it finishes, and between() must then use only what is not
  /// the store (step_count(), exits(), list(), ...). If between() stops the run there, one
  /// more step is taken (and between() called after it): the state is whole again on return.
  Step run_fused(Step max_steps, const std::function<bool()>& between,
                 const StateReads& reads = {});
  /// Runs n steps, or fewer if after_step() returns false (it is called after every step, as
  /// run_fused's between(); `reads` as there, and the state after the last step is always
  /// whole): runs of fused steps with run_fused, the others with step(). Returns the steps
  /// taken.
  Step advance(Step n, const std::function<bool()>& after_step, const StateReads& reads = {});
  /// False between a step that applied the next one's kick-drift ahead (see run_fused) and
  /// that next step: the store then holds neither step's state.
  bool state_whole() const { return !drifted_ahead_; }

  const SimParams& params() const { return params_; }
  /// The state at the end of the last step, to write to between steps (applies a deferred
  /// second half-kick first). The next step then runs phase by phase: it checks afresh
  /// whether it needs a rebuild. Call it again after every step(): a reference kept across
  /// step() sees velocities without that step's second half-kick. Throws std::logic_error
  /// while the state is not whole (state_whole(): a drift ahead that `reads` allowed).
  ParticleStore& mutable_store() {
    finish_kick();
    next_drift_known_ = false;
    // Grains may be moved by any distance: the near list is filtered again.
    near_moved_ = std::numeric_limits<double>::infinity();
    return store_;
  }
  /// The same to read: it leaves the next step free to run as one fused sweep (and throws as
  /// mutable_store() does).
  const ParticleStore& store() const {
    finish_kick();
    return store_;
  }
  /// The near list: what the pair pass evaluates; it holds every contact history.
  const NeighborList& list() const { return list_; }
  NeighborList& list() { return list_; }
  /// The Verlet list (pairs within the skin at the last build) the near list is filtered
  /// from; its history is stale.
  const NeighborList& candidates() const { return candidates_; }
  const CellGrid& grid() const { return grid_; }
  Step step_count() const { return step_; }
  double time() const { return time_at(step_); }
  /// The time at the end of step s, as time() will give it then.
  double time_at(Step s) const { return static_cast<double>(s) * params_.contact.dt; }
  /// Exits of the last step, in id order.
  const std::vector<ExitEvent>& exits() const { return exits_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  /// Near lists filtered without a rebuild.
  std::int64_t refilters() const { return refilters_; }
  /// Wall time spent in list rebuilds (sort, reorder, build, filter) and in refilters
  /// without a rebuild, in seconds: timings only, never results.
  double rebuild_seconds() const { return rebuild_seconds_; }
  double refilter_seconds() const { return refilter_seconds_; }
  /// Steps that ran as one sweep over the blocks (NeighborParams::fused_step).
  std::int64_t fused_steps() const { return fused_steps_; }
  /// Fused steps that applied the next step's kick-drift ahead (run_fused).
  std::int64_t drifts_ahead() const { return drifts_ahead_; }
  /// The fused sweep's current shares of the work per thread (ThreadBalance).
  const std::vector<double>& thread_shares() const { return balance_.current(); }
  /// The fused sweeps' balance: their per-thread times (timing(), empty on one thread) and
  /// the last one's shares and seconds (last_shares(), last_seconds()).
  const ThreadBalance& thread_balance() const { return balance_; }
  /// Whether the last fused sweep ran downwards (they alternate; block_sweep.hpp).
  bool last_sweep_down() const { return sweep_epoch_ % 2 == 1; }
  /// Ids of grains taken out because they fell out of the grid (recirculation off only).
  const std::vector<ParticleId>& lost() const { return lost_; }
  const std::vector<Index>& wall_candidates() const { return wall_candidates_; }
  const std::vector<Index>& floor_candidates() const { return floor_candidates_; }
  /// Translational kinetic energy per mobile grain (fixed summation order).
  double kinetic_energy_per_grain() const;
  /// Removes particles (e.g. the plugs of the orifices) and rebuilds the lists, keeping the
  /// contact history of the others.
  void remove_particles(const std::vector<std::uint8_t>& drop);
  /// Forces a list rebuild (and re-sort, unless the policy is kNever) now.
  void rebuild();

 private:
  /// The exit line and the line below which grains are recirculated or dropped.
  WatchLines watch_lines() const;
  /// Grains below this fell out of the grid (dropped when recirculation is off).
  double lost_below_y() const;
  void detect_exits_and_recirculate(const DriftReport& drift);
  void drop_lost_grains();
  /// rebuild(), where prior_index[i] is the index particle i had when the list was built.
  void rebuild_from(std::span<const Index> prior_index);
  void collect_flat_wall_candidates();
  /// Pair and wall forces, called by every thread of a team (a team function).
  void forces_team(bool update_history);
  /// forces_team in a region of its own.
  void evaluate_forces(bool update_history);
  /// Team function after complete forces: the report of the next step's kick-drift
  /// (predict_kick_drift over the team) into next_drift_.
  void predict_next_drift_team(const WatchLines& lines);
  /// Whether the step's structure allows one sweep (full-height blocks contiguous in
  /// storage); next_step_fuses() also needs the next drift known and calling for no rebuild.
  bool can_fuse() const;
  /// Whether a step whose kick-drift gives report r needs a list rebuild first.
  bool must_rebuild(const DriftReport& r) const;
  /// Whether, without a rebuild, it needs the near list filtered again first.
  bool must_refilter(const DriftReport& r) const;
  /// Filters the near list from the candidates at the current positions: fresh ones (their
  /// history) or, for a refilter, the ones it came from (its history goes back to them).
  void filter_near_list(NeighborList::FilterFrom from);
  /// filter_near_list as a team function, each thread filtering the blocks of its sweep
  /// (shares as for fused_sweep_team; empty: even).
  void filter_near_list_team(NeighborList::FilterFrom from, std::span<const double> shares);
  /// After a filter begun at `started`: the motion bound starts again, and refilters are
  /// counted and timed.
  void near_list_filtered(NeighborList::FilterFrom from,
                          std::chrono::steady_clock::time_point started);
  /// Returns the near list's history to the candidates and filters it again.
  void refilter();
  /// Whether the list must be refiltered between steps for the next step to fuse.
  bool refilter_due() const;
  /// Between steps: refilters now if the next step would otherwise have to (so that it
  /// still fuses).
  void refilter_between_steps();
  /// Whether the next step will be one fused sweep (run_fused's test, also for step()).
  bool next_step_fuses() const;
  /// run_fused's bookkeeping before and after each fused step's sweep; the sweep itself is
  /// fused_sweep_team.
  DriftReport begin_fused_step();
  void end_fused_step(const DriftReport& drift);
  /// The fused step's team function (block_sweep.hpp): returns this thread's part of the next
  /// step's report (run_fused gathers them). Thread s takes the fraction shares[s] of the
  /// blocks' work.
  /// drifted: the step's kick-drift was applied ahead (skip it); ahead: apply the next
  /// step's at each block's finish instead of predicting it.
  DriftReport fused_sweep_team(bool pending, bool drifted, bool ahead, const WatchLines& lines,
                               std::span<const double> shares);
  /// Whether a fused step whose kick-drift gave `drift` may apply the next one's ahead:
  /// nobody reads the state after it, and no exit or removal scan reads its positions.
  bool may_drift_ahead(const DriftReport& drift, const StateReads& reads) const;

  /// Applies the deferred second half-kick, if any (logically const: completes the step).
  void finish_kick() const;
  double gravity() const;
  /// Whether the step's regions run on the whole team (see parallel_min_particles).
  bool parallel_step() const;

  SimParams params_;
  // The second half-kick of a step is deferred into the next step's first pass (same
  // arithmetic, one pass less) unless someone looks at the state in between.
  mutable ParticleStore store_;
  mutable bool kick_pending_ = false;
  // The store holds the next step's kick-drift already (run_fused's drift ahead): x and v
  // half a step on, forces reset; next_drift_ is its report.
  bool drifted_ahead_ = false;
  CellGrid grid_;
  CellSort cells_;
  NeighborList list_;
  NeighborList candidates_;
  // Bound on how far any particle has moved since the near list was filtered (a sum of the
  // steps' largest moves).
  double near_moved_ = 0.0;
  std::int64_t refilters_ = 0;
  Recirculator recirculator_;
  Step step_ = 0;
  std::int64_t rebuilds_ = 0;
  double rebuild_seconds_ = 0.0, refilter_seconds_ = 0.0;
  std::vector<ExitEvent> exits_;
  std::vector<ParticleId> lost_;
  // Grains that can touch a side wall or the analytic floor before the next build.
  std::vector<Index> wall_candidates_, floor_candidates_;
  // The next step's kick-drift report, computed from the complete forces at the end of a
  // step; unknown after anything that changes the state between steps.
  bool next_drift_known_ = false;
  DriftReport next_drift_;
  SweepMarks marks_;
  long sweep_epoch_ = 0;
  // The fused step's shares of the work per thread, from the threads' measured speeds.
  ThreadBalance balance_;
  std::int64_t fused_steps_ = 0;
  std::int64_t drifts_ahead_ = 0;
};

}  // namespace silodem
