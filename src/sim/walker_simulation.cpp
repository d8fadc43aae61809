#include "iwander_cbmpc/sim/walker_simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/variable_admittance.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"

namespace iwander_cbmpc {
namespace sim {

const char* toString(ControllerKind kind) {
  return kind == ControllerKind::kCbmpc ? "cbmpc" : "admittance";
}

TrialResult runTrial(const WorldFile& world, const TrialSettings& s) {
  const bool blindfolded = s.waypoints.empty();
  if (blindfolded && !world.has_goal) {
    throw std::invalid_argument("world '" + world.name + "' has no goal for a blindfolded user");
  }
  const double period = s.cbmpc.ocp.step_s;
  constexpr int kSubsteps = 4;  // LiDARs and base at 40 Hz, the controller at 1 / T
  const double dt = period / kSubsteps;

  CbmpcController cbmpc(s.cbmpc);
  VariableAdmittance baseline(s.admittance, s.cbmpc.footprint, s.cbmpc.ocp.input_limit);
  const LegModel legs;
  perception::FusionSettings fusion_settings;
  fusion_settings.footprint = s.cbmpc.footprint;
  fusion_settings.max_points = s.cbmpc.ocp.max_obstacles;
  // The user's legs move with the walker: they are self hits, not obstacles (the OCP takes
  // every point as static in the start frame, so a leg on the rear face would forbid turning
  // and backing up). One box around both legs, 2 cm larger than the leg circles.
  if (legs.enabled) {
    constexpr double kPad = 0.02;
    const double r = legs.radius + kPad;
    perception::SelfHitBox box;
    box.min = Eigen::Vector3d(std::min(legs.left.x(), legs.right.x()) - r,
                              std::min(legs.left.y(), legs.right.y()) - r,
                              -std::numeric_limits<double>::infinity());
    box.max = Eigen::Vector3d(std::max(legs.left.x(), legs.right.x()) + r,
                              std::max(legs.left.y(), legs.right.y()) + r,
                              std::numeric_limits<double>::infinity());
    fusion_settings.self_hit_boxes.push_back(box);
  }
  perception::ScanFusion fusion(fusion_settings);
  LidarSim front(frontRightLidar(), s.seed * 2u + 1u);
  LidarSim rear(rearLeftLidar(), s.seed * 2u + 2u);
  SimulatedUserSettings user_settings = s.user;
  user_settings.seed = s.seed;
  SimulatedUser user = blindfolded ? SimulatedUser::blindfolded(user_settings, world.goal)
                                   : SimulatedUser::sighted(user_settings, s.waypoints, {});
  OmniBase base(s.base, s.cbmpc.footprint, world.start, s.start_time_s);

  TrialResult r;
  r.min_clearance = std::numeric_limits<double>::infinity();
  double t = s.start_time_s;
  Wrench wrench = user.wrench(t, base.pose(), base.velocity());
  Input command = Input::Zero();
  const int periods = static_cast<int>(std::ceil(s.timeout_s / period));
  for (int k = 0; k < periods && !user.reachedGoal(); ++k) {
    fusion.clear();
    fusion.addScan(front.scan(world.world, base.pose(), legs, t), front.settings().mount);
    fusion.addScan(rear.scan(world.world, base.pose(), legs, t), rear.settings().mount);
    const PointList& obstacles = fusion.obstacles();
    if (s.controller == ControllerKind::kCbmpc) {
      StepInput in;
      in.wrench = wrench;
      in.velocity = base.velocity();
      in.obstacles = obstacles;
      const StepResult& step = cbmpc.step(in);
      command = step.command;
      r.max_slack = std::max(r.max_slack, step.max_slack);
      if (step.outcome == StepOutcome::kFallback) {
        ++r.fallbacks;
        r.last_fallback = std::string(toString(step.reason)) + ": " + step.message;
      }
      r.solve_times_ms.push_back(1e3 * step.solve_time_s);
    } else {
      command = baseline.step(base.velocity(), wrench, obstacles, period);
    }
    for (int j = 0; j < kSubsteps; ++j) {
      const WorldPose before = base.pose();
      base.step(world.world, command, dt);
      t += dt;
      r.path_length += (base.pose().head<2>() - before.head<2>()).norm();
      r.min_clearance = std::min(r.min_clearance,
                                 world.world.clearance(base.pose(), s.cbmpc.footprint));
      wrench = user.wrench(t, base.pose(), base.velocity());
    }
    r.trajectory.push_back(base.pose());
  }
  r.reached_goal = user.reachedGoal();
  r.duration_s = t - s.start_time_s;
  r.collisions = static_cast<int>(base.collisions().size());
  return r;
}

}  // namespace sim
}  // namespace iwander_cbmpc
