#include "iwander_cbmpc/sim/closed_loop.h"

#include <algorithm>
#include <limits>

namespace iwander_cbmpc {
namespace sim {

ClosedLoopRun runClosedLoop(CbmpcController& controller, const PointWorld& world,
                            const WorldPose& start, const UserPush& user, int steps,
                            double start_time_s) {
  const double t = controller.settings().ocp.step_s;
  const int max_points = controller.settings().ocp.max_obstacles;
  ClosedLoopRun run;
  run.min_clearance = std::numeric_limits<double>::infinity();
  run.steps.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  WorldPose pose = start;
  StepInput input;
  for (int k = 0; k < steps; ++k) {
    const Wrench push = user(k, pose);
    const Eigen::Vector2d force = PointWorld::toBaseFrame(pose, push.head<2>());
    input.wrench = Wrench(force.x(), force.y(), push.z());
    input.velocity = controller.previousCommand();  // an ideal drive tracks its command
    world.nearestInBaseFrame(pose, max_points, input.obstacles);
    const StepResult& r = controller.step(input);
    pose = PointWorld::advance(pose, r.command, t);

    ClosedLoopStep s;
    s.time_s = start_time_s + (k + 1) * t;
    s.pose = pose;
    s.command = r.command;
    s.clearance = world.clearance(pose);
    s.max_slack = r.max_slack;
    s.solve_time_s = r.solve_time_s;
    s.outcome = r.outcome;
    s.reason = r.reason;
    run.min_clearance = std::min(run.min_clearance, s.clearance);
    run.max_slack = std::max(run.max_slack, s.max_slack);
    if (r.outcome == StepOutcome::kFallback) ++run.fallbacks;
    run.steps.push_back(s);
  }
  return run;
}

}  // namespace sim
}  // namespace iwander_cbmpc
