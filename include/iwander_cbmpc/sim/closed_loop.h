// Closed-loop runs of the CB-MPC in a PointWorld with a scripted user: each period the user's
// wrench (a world-frame force held toward its goal, and a torque) is mapped into the base
// frame, the N_obs nearest points are handed over, and the walker moves with the command.
// The demo and the closed-loop tests share this loop, so what the demo prints is what is tested.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/sim/point_world.h"

namespace iwander_cbmpc {
namespace sim {

/// The user's push at step k and pose: force in the WORLD frame [N, N] and torque [N m].
using UserPush = std::function<Wrench(int step, const WorldPose& pose)>;

struct ClosedLoopStep {
  double time_s = 0.0;
  WorldPose pose = WorldPose::Zero();
  Input command = Input::Zero();
  double clearance = 0.0;     ///< true clearance to every world point after the move [m]
  double max_slack = 0.0;
  double solve_time_s = 0.0;
  StepOutcome outcome = StepOutcome::kSolved;
  FallbackReason reason = FallbackReason::kNone;
};

struct ClosedLoopRun {
  std::vector<ClosedLoopStep> steps;
  double min_clearance = 0.0;
  double max_slack = 0.0;
  int fallbacks = 0;
};

/// Runs `steps` periods from `start` at time `start_time_s`. The controller is used as it is
/// (its history carries over).
ClosedLoopRun runClosedLoop(CbmpcController& controller, const PointWorld& world,
                            const WorldPose& start, const UserPush& user, int steps,
                            double start_time_s);

}  // namespace sim
}  // namespace iwander_cbmpc
