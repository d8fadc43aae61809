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
// 0 (braking_jerk = 1e-20 is a valid setting; the C-API fuzz harness drives it).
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
  // The stop keeps the direction of the last command: u_k = s_k u_{-1}, s falling from 1 to 0.
  // A scaled command keeps the sign of every CBF rate n^T (omega J O - v), so a command that
  // was safe stays safe while it fades; braking each channel at its own limit instead stops the
  // turn before the slide (or the other way round) and swings a corner into what the walker
  // was sliding past.
  Input v;
  for (int d = 0; d < 3; ++d) v[d] = std::isfinite(previous[d]) ? previous[d] : 0.0;
  // The scalar's limits are the tightest of the channels' (each channel's |a| and |jerk| are
  // |v_d| times the scalar's); its running acceleration is that of the channel that takes
  // longest to stop (the leader), whose profile the scaled stop therefore continues exactly.
  double scale_decel = HUGE_VAL;
  double scale_jerk = HUGE_VAL;
  int leader = -1;
  double longest = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double speed = std::abs(v[d]);
    if (speed == 0.0) continue;
    scale_decel = std::min(scale_decel, braking.deceleration[d] / speed);
    scale_jerk = std::min(scale_jerk, braking.jerk[d] / speed);
    const double time_to_stop = speed / braking.deceleration[d];
    if (leader < 0 || time_to_stop > longest) {
      leader = d;
      longest = time_to_stop;
    }
  }
  if (leader < 0) return Input::Zero();
  const double dir = v[leader] > 0.0 ? 1.0 : -1.0;
  // A positive acceleration is cut at once: braking never adds speed, even if that one step
  // exceeds the jerk limit; from then on the jerk limit holds.
  double a = std::isfinite(previous2[leader]) ? dir * (v[leader] - previous2[leader]) / step_s
                                               : 0.0;
  a = std::clamp(a / std::abs(v[leader]), -scale_decel, 0.0);
  const double s = brakeChannel(1.0, a, scale_decel, scale_jerk * step_s, step_s);
  return s * v;
}

}  // namespace iwander_cbmpc
