// The safe default: a jerk- and deceleration-limited stop from the last applied command.
// Used whenever the optimiser's plan cannot be trusted (failure, non-finite numbers, a failed
// re-check, invalid input). It never adds speed: a running positive acceleration is cut at once
// (the one place where the jerk limit yields to safety); from then on each channel's speed
// decreases with |acceleration| <= deceleration and |jerk| <= jerk, down to exactly 0.
#pragma once

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// The next command of the stop, per channel, given the last two applied commands
/// (u_{-1}, u_{-2}) and the period T. The acceleration (u - u_{-1}) / T stays within
/// `deceleration` and, once braking, changes by at most `jerk` T per step; the velocity reaches
/// 0 and stays there.
Input brakingCommand(const BrakingSettings& braking, const Input& previous,
                     const Input& previous2, double step_s);

}  // namespace iwander_cbmpc
