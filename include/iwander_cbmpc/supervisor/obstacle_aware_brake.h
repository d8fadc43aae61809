// The stop the supervisor commands when no plan can be trusted. core/braking.h's profile keeps
// the direction of the last command while it fades, which is smooth but blind: moving toward a
// wall it keeps moving toward it. This one looks at the points: it rolls out a few stops that
// all respect the base's limits and takes the first that keeps every point's barrier at or
// above its floor (min(h_0, ocp.safety_margin), as the OCP's rows do) until the walker stands:
//   1. gentle       core/braking.h: deceleration and jerk limited, the command's direction kept;
//   2. firm         the direction kept, at the deceleration limit from the first step (the jerk
//                   limit yields, as it already does when braking cuts a positive acceleration);
//   3. per channel  each channel at its own deceleration limit (the direction is not kept:
//                   the yaw rate, usually the shortest to stop, no longer sweeps a corner on).
// When none keeps the floor (the walker was moving toward something faster than the base can
// stop), the one that keeps the largest margin is used and the plan says so. The rollouts use
// 4 substeps per period (zero-order hold, exact rotation per substep): finer than the OCP's
// Euler steps, so a brake accepted here is not one the OCP's discretisation lets through.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {
namespace supervisor {

enum class BrakeProfile { kGentle, kFirm, kPerChannel };
const char* toString(BrakeProfile profile);

/// Substeps per period of the rollouts below (zero-order hold, exact rotation per substep):
/// finer than the OCP's Euler steps, so a stop accepted here is not one the OCP's
/// discretisation lets through.
constexpr int kRolloutSubsteps = 4;

/// min over points i and rollout instants of h_i - floors[i] while the base, from the pose of
/// now, follows `commands` (one per period of step_s); +inf without points. It returns as soon
/// as the margin falls below `stop_below` (then the value is only known to be below it).
double rolloutMargin(const FootprintCbf& cbf, const InputSequence& commands, double step_s,
                     const PointList& points, const std::vector<double>& floors,
                     double stop_below = -HUGE_VAL);

/// Each channel of u1 falling at its own deceleration limit until rest, one command per period
/// from the next period on (at most max_periods); false if it is still moving after them.
bool perChannelStop(const Input& u1, const Eigen::Vector3d& deceleration, double step_s,
                    int max_periods, InputSequence& out);

struct BrakeDecision {
  Input command = Input::Zero();   ///< the first command of the chosen stop
  BrakeProfile profile = BrakeProfile::kGentle;
  /// min over points and rollout instants of h - floor for the chosen stop [m]; +inf without
  /// points. >= 0 (within 1e-9) when keeps_floor.
  double min_margin = 0.0;
  bool keeps_floor = true;
  double stop_time_s = 0.0;        ///< until the chosen stop stands still [s]
};

class ObstacleAwareBrake {
 public:
  /// `settings` must pass validate() (the supervisor's owner checks it).
  explicit ObstacleAwareBrake(const CbmpcSettings& settings);

  /// The stop from the last two applied commands (clamped onto the input limits: a command
  /// beyond them never moved the walker faster) against `points` (base frame, now).
  BrakeDecision decide(const PointList& points, const Input& previous, const Input& previous2);

  /// Longest stop rolled out [periods]; a profile still moving after it counts as not stopping.
  static constexpr int kMaxPeriods = 100;

 private:
  /// Fills profile_ with the commands of `profile` until it stands; false if it does not stand
  /// within kMaxPeriods.
  bool buildProfile(BrakeProfile profile, const Input& u1, const Input& u2);
  CbmpcSettings settings_;
  FootprintCbf cbf_;
  InputSequence profile_;
  std::vector<double> floors_;
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
