// The last check on a CB-MPC command: the base can still stop short of every surface it has
// seen. Not in the paper. The OCP's model takes a command at once and the OCP sees only the
// max_points thinned points; the base (deceleration limits of braking.deceleration) needs
// v^2 / (2 a) to stop, and thinning can hide a surface behind a nearer point a few cm
// beside it. In the randomised campaign the walker cruised at 0.8 m/s 4 cm beside a box
// while the corner of the next box, inside the 0.32 m it needed to stop, was represented by
// a point 5 cm to its side that the walker would pass: the OCP asked for 0.06 m/s one period
// before the contact.
//
// The guard rolls out the base from its velocity now: the first period ramps each channel
// toward s u at its limit (braking.deceleration, the base's acceleration limits in the
// simulator), then each channel falls to rest at its limit, in 4 substeps per period with the
// exact mean velocity of each. It checks every surface point of the period, unthinned
// (perception::ScanFusion::surfacePoints), against the OCP's floor min(h_0, ocp.safety_margin),
// and between substeps too: the face values are linear along a straight substep, so the
// barrier's minimum over it is found exactly; where the base turns, less the arc's offset from
// that chord, which is zero at the substep's ends (the poses there are exact) and largest in
// its middle. (Subtracted whole at the ends too, the offset cut to zero every turn away from a
// point resting at its floor: the walker froze 1-2 s beside boxes it was turning from.) The
// substeps move by the mean velocity at the midpoint heading: exact for a constant twist, off
// by microns while a channel ramps and the base turns (at most 1.7 um against a fine
// integration of 400 random rollouts, test_stopping_guard). It hands back s = 1 if that keeps every floor, else the s a
// bisection to 1/64 finds (only an s it checked; 0 when none keeps them: then the base is
// already moving toward something faster than it can stop, and the strongest stop it can
// command is 0).
// Scaling keeps the command's direction, so the user's steering survives a slow-down. Points
// farther than the rollout can reach are skipped, so in free space it costs one reach test per
// point.
#pragma once

#include <array>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {
namespace supervisor {

class StoppingGuard {
 public:
  /// `settings` must pass validate() (the supervisor's owner checks it).
  explicit StoppingGuard(const CbmpcSettings& settings);

  /// The fraction s of `command` (1, or the largest found by bisection) for which the base,
  /// moving at `velocity` now (body frame), can take s `command` for a period and still stop
  /// within the floors of `surface_points` (base frame, now). 0 for a non-finite argument.
  double stoppableFraction(const PointList& surface_points, const Input& velocity,
                           const Input& command);

  /// Bisection steps below 1 (s is found to 2^-kBisections).
  static constexpr int kBisections = 6;

 private:
  /// How far any point of the footprint can travel along the rollout [m].
  double reach(const Input& from, const Input& command) const;
  /// The substeps' mean velocities from `from` with `command` for a period, then the stop.
  void buildProfile(const Input& from, const Input& command);
  /// Whether that rollout keeps every candidate's floor, between substeps too.
  bool stoppable(const Input& from, const Input& command);

  CbmpcSettings settings_;
  FootprintCbf cbf_;
  double corner_radius_;            ///< centre to a footprint corner [m]
  PointList candidates_;            ///< the points the whole command's rollout can reach
  std::vector<double> candidate_h_;
  std::vector<double> candidate_floors_;
  PointList near_;                  ///< of those, the ones the rollout being tried can reach
  std::vector<double> near_floors_;
  std::vector<std::array<double, kFaceCount>> before_;  ///< face values at a substep's start
  InputSequence profile_;
  std::vector<double> travel_left_;  ///< per substep: how far a point can still move [m]
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
