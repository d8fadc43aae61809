// The safe default: a jerk- and deceleration-limited stop from the last applied command.
// Used whenever the optimiser's plan cannot be trusted (failure, non-finite numbers, a failed
// re-check, invalid input). The stop keeps the direction of the last command: every command is
// u_k = s_k u_{-1} with s falling from 1 to exactly 0, so a command that kept every CBF rate's
// sign keeps it while it fades, and a coordinated slide-and-turn past an obstacle stays
// coordinated. It never adds speed: a running positive acceleration is cut at once (the one
// place where the jerk limit yields to safety). Each channel's |acceleration| stays within its
// deceleration limit and its |jerk| within its jerk limit, except on the first step for a
// channel whose running acceleration was out of proportion with the others' (the channels are
// aligned onto one profile there; the leader, the channel that takes longest to stop, keeps
// its own acceleration exactly).
#pragma once

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// The next command of the stop given the last two applied commands (u_{-1}, u_{-2}) and the
/// period T: s u_{-1} with s in [0, 1]. A non-finite channel of u_{-1} is stopped at once.
/// Per channel the acceleration (u - u_{-1}) / T stays within `deceleration` and, once braking,
/// changes by at most `jerk` T per step (see above for the first step); the velocity reaches 0
/// and stays there.
Input brakingCommand(const BrakingSettings& braking, const Input& previous,
                     const Input& previous2, double step_s);

}  // namespace iwander_cbmpc
