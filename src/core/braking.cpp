#include "iwander_cbmpc/core/braking.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {
namespace {

// Speed still lost if the (negative) acceleration `a` is ramped back to 0 at `da` per step:
// T sum_{i>=1} (|a| - i da)^+.
double releaseLoss(double a, double da, double step_s) {
  double loss = 0.0;
  for (double r = -a - da; r > 0.0; r -= da) loss += r * step_s;
  return loss;
}

// One channel, in the direction of motion: speed > 0, a <= 0 the current acceleration.
// Returns the next speed.
double brakeChannel(double speed, double a, double a_max, double da, double step_s) {
  // Land exactly on zero when one step of at most one jerk quantum gets there: the step after
  // it (acceleration back to 0) then also stays within the jerk limit.
  const double land = -speed / step_s;
  if (land >= a - da && land >= -da) return 0.0;
  // Otherwise the hardest admissible acceleration that can still be released before the
  // speed reaches zero (no overshoot into a sudden stop).
  const double candidates[] = {std::max(a - da, -a_max), a, std::min(a + da, 0.0)};
  for (double c : candidates) {
    const double next = speed + c * step_s;
    if (next >= releaseLoss(c, da, step_s)) return next;
  }
  // Already braking harder than the speed left allows: release as fast as the limit permits.
  return std::max(speed + candidates[2] * step_s, 0.0);
}

}  // namespace

Input brakingCommand(const BrakingSettings& braking, const Input& previous,
                     const Input& previous2, double step_s) {
  Input next;
  for (int d = 0; d < 3; ++d) {
    const double v = previous[d];
    if (!std::isfinite(v) || v == 0.0) {
      next[d] = 0.0;
      continue;
    }
    const double dir = v > 0.0 ? 1.0 : -1.0;
    // A positive acceleration is cut at once: braking never adds speed, even if that one step
    // exceeds the jerk limit; from then on the jerk limit holds.
    double a = std::isfinite(previous2[d]) ? dir * (v - previous2[d]) / step_s : 0.0;
    a = std::clamp(a, -braking.deceleration[d], 0.0);
    next[d] = dir * brakeChannel(std::abs(v), a, braking.deceleration[d],
                                 braking.jerk[d] * step_s, step_s);
  }
  return next;
}

}  // namespace iwander_cbmpc
