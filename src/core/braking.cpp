#include "iwander_cbmpc/core/braking.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {
namespace {

// Terms up to which releaseLoss() sums one by one (the sane settings: |a| / da is a handful).
constexpr double kMaxSummedTerms = 10000.0;

// Speed still lost if the (negative) acceleration `a` is ramped back to 0 at `da` per step:
// T sum_{i>=1} (|a| - i da)^+. Term by term while there are few terms; in closed form
// (m terms: T m (|a| - da (m + 1) / 2)) when the jerk is tiny against the acceleration, where
// the loop ran |a| / da times, and forever once da fell below the rounding step of |a| or to
// 0 (seen while writing the C-API fuzz harness of issue 6: braking_jerk = 1e-20 is valid).
double releaseLoss(double a, double da, double step_s) {
  const double magnitude = -a;
  if (!(magnitude > da)) return 0.0;  // no term is positive (also: NaN)
  if (!(da > 0.0)) return HUGE_VAL;   // never released
  const double terms = std::ceil(magnitude / da) - 1.0;  // i >= 1 with |a| - i da > 0
  if (terms <= kMaxSummedTerms) {
    double loss = 0.0;
    for (double r = magnitude - da; r > 0.0; r -= da) loss += r * step_s;
    return loss;
  }
  const double loss = step_s * terms * (magnitude - da * (terms + 1.0) / 2.0);
  return std::isfinite(loss) ? std::max(loss, 0.0) : HUGE_VAL;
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
