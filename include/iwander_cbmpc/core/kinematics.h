// Omnidirectional base kinematics, paper Eq. (2), discretised with forward Euler:
//   x_{k+1} = x_k + T [cos(th) vx - sin(th) vy,  sin(th) vx + cos(th) vy,  omega].
#pragma once

#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// g(x, u) of Eq. (2): the start-frame velocity of a base at pose x commanded with body input u.
State startFrameVelocity(const State& x, const Input& u);

/// One Euler step of Eq. (2).
State propagate(const State& x, const Input& u, double step_s);

/// x_0 = 0 and x_{k+1} = propagate(x_k, u_k): returns u.size() + 1 states into `states`.
void rollout(const InputSequence& inputs, double step_s, StateTrajectory& states);

}  // namespace iwander_cbmpc
