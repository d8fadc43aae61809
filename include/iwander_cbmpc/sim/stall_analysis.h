// Why a walker stood still. Every episode that does not reach its goal must be
// explained, never a freeze in free space: a reactive safety layer may hold a user who
// pushes into an obstacle (that is its job); it must never hold one whose intended motion is
// free. This module tells the two apart from a trial's 40 Hz time series.
//
// At each sample the walker is *stalled* when it is at rest (|v_xy| < rest_speed and
// |omega| < rest_yaw_rate) while the user pushes (|F_xy| >= push_force or |tau| >= push_torque).
// For a stalled sample the user's intended motion is the controller's own admittance reference
// (core/admittance_reference.h: the sample's wrench held over the horizon N T from the
// sample's velocity), composed onto the sample's pose. With c(t) the exact clearance of the
// footprint to the world (sim::World) along that reference and c_0 the walker's own, the
// stall is
//   - *held* when c(t_k) < floor + (c_0 - floor) exp(-gamma t_k) - bound_tolerance at one of
//     the reference's N poses, floor = min(c_0, safety_margin): the user asks for more than
//     the CBFs allow (a push into an obstacle, or toward it faster than gamma permits), so the
//     controller must deviate from it and may stop;
//   - *free* otherwise: what the user asks for keeps the CBFs' bound within 2 s (it is in open
//     space, slides along a wall or turns away from it), yet the walker does not move.
// A freeze starts when the trailing freeze_window_s (2 s) holds freeze_duration_s (1 s) of free
// stall, and ends when the window holds none (a walker that creeps, or whose samples flicker
// between held and free, stays frozen). It is *in free space* when the walker kept at least
// free_space_clearance (0.3 m, the guard distance) from everything at every free-stall sample
// of it, *at an obstacle* otherwise. A freeze is a defect whatever the episode's outcome; the
// campaign counts freezes in every episode. The clearance
// is the true distance to the nearest obstacle, not the controller's per-face barrier, so a
// freeze also shows where the face-wise CBFs are more cautious than the geometry.
//
// Why these thresholds: a 5 N push moves the reference 0.28 m in 2 s from rest with the
// paper's M = D = 20, so a walker below 2 cm/s under it is not following; a CB-MPC that slows
// for an obstacle (h' >= -gamma h) only stalls within about 1 / gamma = 1 s of reaching it, well
// inside the 2 s reference; 1 s of free stall is far longer than the reversal of a push or a
// one-step braking fallback (0.1 s); the 5 mm tolerance is well above the ray-cast and solver
// noise of a walker resting at the margin, and small against the 28 cm a 5 N push asks for.
#pragma once

#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {

struct StallCriteria {
  double rest_speed = 0.02;        ///< at rest below this translational speed [m/s]
  double rest_yaw_rate = 0.05;     ///< ... and this yaw rate [rad/s]
  double push_force = 5.0;         ///< the user pushes with at least this |F_xy| [N] ...
  double push_torque = 3.0;        ///< ... or this |tau_z| [N m]
  double bound_tolerance = 0.005;  ///< held: the reference breaks the CBF bound by this [m]
  double freeze_duration_s = 1.0;  ///< this much free stall ... [s]
  double freeze_window_s = 2.0;    ///< ... within this window is a freeze [s]
  /// A freeze at least this far from everything is in free space [m].
  double free_space_clearance = kGuardDistance;
};

struct StallReport {
  double stalled_s = 0.0;            ///< time at rest while the user pushed [s]
  double held_s = 0.0;               ///< ... of which with the reference into an obstacle [s]
  double free_s = 0.0;               ///< ... of which with the reference free [s]
  int freezes = 0;                   ///< freezes (see above)
  int free_space_freezes = 0;        ///< ... of which in free space
  double longest_freeze_s = 0.0;     ///< the longest freeze [s] ...
  double longest_freeze_at_s = 0.0;  ///< ... its start, trial time [s] ...
  double longest_freeze_clearance = 0.0;  ///< ... and the walker's least clearance in it [m]
  double final_push_fraction = 0.0;  ///< share of the last 5 s in which the user pushed
  bool final_held = false;           ///< the last stalled sample of the last 5 s was held
};

/// The stalls of one trial. `controller` gives the admittance, footprint, period and horizon
/// of the reference (the same for both controllers: the AC has no reference of its own, and
/// the question "was the user's motion free" does not depend on the controller).
/// Throws std::invalid_argument on invalid criteria (non-finite, or not > 0).
StallReport analyseStalls(const World& world, const CbmpcSettings& controller,
                          const std::vector<TrialSample>& samples,
                          const StallCriteria& criteria = StallCriteria());

}  // namespace sim
}  // namespace iwander_cbmpc
