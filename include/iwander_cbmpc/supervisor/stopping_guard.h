// The last check on a CB-MPC command: the base can still stop short of every surface it has
// seen. Not in the paper. The OCP's model takes a command at once and the OCP sees only the
// max_points thinned points; the base (deceleration limits of braking.deceleration) needs
// v^2 / (2 a) to stop, and thinning can hide a surface behind a nearer point a few cm
// beside it. In the randomised campaign the walker cruised at 0.8 m/s 4 cm beside a box
// while the corner of the next box, inside the 0.32 m it needed to stop, was represented by
// a point 5 cm to its side that the walker would pass: the OCP asked for 0.06 m/s one period
// before the contact.
//
// The guard rolls out "hold s u for one period, then each channel at its deceleration limit to
// rest" (obstacle_aware_brake.h's rollout) against every surface point of the period, unthinned
// (perception::ScanFusion::surfacePoints), with the OCP's floors min(h_0, ocp.safety_margin).
// It hands back the largest s in [0, 1] (1, or a bisection to 1/64) that keeps every floor;
// s = 0 always does. Scaling keeps the command's direction, so the user's steering survives a
// slow-down. Points farther than the rollout can reach are skipped, so in free space it costs
// one reach test per point.
#pragma once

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

  /// The largest fraction s of `command` that the base can take and still stop within the
  /// floors of `surface_points` (base frame, now); 1 when the whole command can.
  double stoppableFraction(const PointList& surface_points, const Input& command);

  /// Bisection steps below 1 (s is found to 2^-kBisections).
  static constexpr int kBisections = 6;

 private:
  /// How far any point of the footprint can travel along the rollout of `command` [m].
  double reach(const Input& command) const;
  /// Whether "command for a period, then the stop" keeps every candidate's floor.
  bool stoppable(const Input& command);

  CbmpcSettings settings_;
  FootprintCbf cbf_;
  double corner_radius_;            ///< centre to a footprint corner [m]
  PointList candidates_;            ///< the points the whole command's rollout can reach
  std::vector<double> candidate_h_;
  std::vector<double> candidate_floors_;
  PointList near_;                  ///< of those, the ones the rollout being tried can reach
  std::vector<double> near_floors_;
  InputSequence rollout_;
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
