#include "iwander_cbmpc/core/kinematics.h"

#include <cmath>

namespace iwander_cbmpc {

State startFrameVelocity(const State& x, const Input& u) {
  const double c = std::cos(x.z());
  const double s = std::sin(x.z());
  return State(c * u.x() - s * u.y(), s * u.x() + c * u.y(), u.z());
}

State propagate(const State& x, const Input& u, double step_s) {
  return x + step_s * startFrameVelocity(x, u);
}

void rollout(const InputSequence& inputs, double step_s, StateTrajectory& states) {
  states.resize(inputs.size() + 1);
  states[0].setZero();
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    states[k + 1] = propagate(states[k], inputs[k], step_s);
  }
}

}  // namespace iwander_cbmpc
