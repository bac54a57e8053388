#pragma once
#include <span>
#include <utility>

#include "hooke_history.hpp"
#include "particle_store.hpp"
#include "scene_geometry.hpp"
#include "types.hpp"

namespace silodem {

/// Heights the first half-step watches: where a grain exits and where it is taken out.
struct WatchLines {
  double exit_y = 0;     // the floor line: a grain whose centre passes it has exited
  double removal_y = 0;  // below it a grain is recirculated (or dropped, without recirculation)
};

/// What the first half-step saw, for the rebuild decision and the exit check. The counts let
/// the step skip its serial scans of all particles when nothing crossed a line.
struct DriftReport {
  double max_disp_sq = 0;  // largest squared displacement since the last list build
  long new_exits = 0;      // mobile grains below the exit line not yet marked exited
  long below_removal = 0;  // mobile grains below the removal line
  long nonfinite = 0;      // particles whose displacement is NaN or infinite (unstable run)
  double max_move_sq = 0;  // largest squared distance a particle moves in this step
};

/// Whether a grain crossed the exit or the removal line: the step's exit and removal scans
/// then read (and recirculation moves) the positions the kick-drift left.
inline bool crossed_a_line(const DriftReport& r) { return r.new_exits > 0 || r.below_removal > 0; }

/// First half of velocity Verlet (nve/sphere): v += dt/2 f/m, x += dt v, w += dt/2 t/I;
/// then reset f to gravity (f_y = -m g for mobile grains) and t to 0 for the next
/// accumulation. With `pending_kick`, the previous step's second half-kick (same f) is
/// applied first, in the same pass and with the same arithmetic as a separate pass.
/// Frozen particles have 1/m = 1/I = 0.
DriftReport kick_drift(ParticleStore& s, double dt, double g, const WatchLines& lines,
                       bool pending_kick);

/// The same as a team function: every thread of the region calls it for its share
/// [share.first, share.second) of the particles (the shares cover all, without overlap) and
/// gets the combined report (reduce_report_team).
DriftReport kick_drift_team(ParticleStore& s, double dt, double g, const WatchLines& lines,
                            bool pending_kick, std::pair<long, long> share);

/// kick_drift of the particles [lo, hi) only, by the calling thread, without a report (the
/// fused step predicted it).
void kick_drift_particles(ParticleStore& s, double dt, double g, const WatchLines& lines,
                          bool pending_kick, long lo, long hi);

/// The report the next kick_drift (with the pending kick, or after finish: the same bits)
/// of the particles [lo, hi) will give, computed now from the complete forces without
/// writing anything. It decides before a step whether the step needs a rebuild.
DriftReport predict_kick_drift(const ParticleStore& s, double dt, double g, const WatchLines& lines,
                               long lo, long hi);

/// The next step's kick_drift of the particles [lo, hi), applied now from the complete
/// forces together with the pending second half-kick, and its report: the same bits as
/// predict_kick_drift followed, in the next step, by kick_drift_particles with the pending
/// kick. Used when nothing reads the state between the two steps.
DriftReport kick_drift_ahead(ParticleStore& s, double dt, double g, const WatchLines& lines,
                             long lo, long hi);

/// Both ranges' report (max and integer sums: order-independent).
DriftReport merge_reports(const DriftReport& a, const DriftReport& b);

/// Team function: every thread passes its part and gets the team's merged report (after a
/// barrier).
DriftReport reduce_report_team(const DriftReport& mine);

/// The second half-kick v += dt/2 f/m, w += dt/2 t/I on its own (to make the end-of-step
/// state visible). Team function.
void second_kick(ParticleStore& s, double dt);

/// Side walls and analytic floor for the candidate grains (those that can touch them before
/// the next list build). Team function: call from every thread of a parallel region.
void flat_wall_forces(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                      std::span<const Index> wall_candidates,
                      std::span<const Index> floor_candidates, bool update_history);

/// The same for some candidates, on the calling thread alone (inside or outside a team).
void flat_wall_forces_serial(ParticleStore& s, const SceneGeometry& scene, const HookeParams& p,
                             std::span<const Index> wall_candidates,
                             std::span<const Index> floor_candidates, bool update_history);

}  // namespace silodem
