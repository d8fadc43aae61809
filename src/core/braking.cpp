#include "iwander_cbmpc/core/braking.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {

Input brakingCommand(const BrakingSettings& braking, const Input& previous,
                     const Input& previous2, double step_s) {
  Input next;
  for (int d = 0; d < 3; ++d) {
    const double v = previous[d];
    if (!std::isfinite(v) || v == 0.0) {
      next[d] = 0.0;
      continue;
    }
    const double a_max = braking.deceleration[d];
    const double da = braking.jerk[d] * step_s;  // largest change of acceleration per step
    const double dir = v > 0.0 ? 1.0 : -1.0;
    const double speed = std::abs(v);
    // Acceleration along the motion (negative = braking), clamped into the allowed range.
    double a = std::isfinite(previous2[d]) ? dir * (v - previous2[d]) / step_s : 0.0;
    a = std::clamp(a, -a_max, a_max);
    // Speed still lost while the braking acceleration is ramped back to 0 at the jerk limit:
    // sum_{i>=1} (|a| - i da)^+ T, about a^2 / (2 J).
    double release = 0.0;
    for (double r = -a - da; r > 0.0; r -= da) release += r * step_s;
    if (a < 0.0 && speed <= release) {
      a = std::min(a + da, 0.0);  // release the brake so as to arrive with a ~ 0
    } else {
      a = std::max(a - da, -a_max);  // brake harder, within the jerk and deceleration limits
    }
    double new_speed = speed + a * step_s;
    // A command never reverses direction; a residue below one step of release is dropped.
    if (new_speed <= 0.0 || (a <= 0.0 && new_speed < 0.5 * da * step_s)) new_speed = 0.0;
    next[d] = dir * new_speed;
  }
  return next;
}

}  // namespace iwander_cbmpc
