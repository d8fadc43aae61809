#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/walker_simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"

namespace iwander_cbmpc {
namespace sim {

const char* toString(ControllerKind kind) {
  return kind == ControllerKind::kCbmpc ? "cbmpc" : "admittance";
}

bool parseControllerKind(const std::string& text, ControllerKind& kind) {
  if (text == "cbmpc") {
    kind = ControllerKind::kCbmpc;
  } else if (text == "admittance") {
    kind = ControllerKind::kAdmittance;
  } else {
    return false;
  }
  return true;
}

const char* toString(UserBehaviour behaviour) {
  return behaviour == UserBehaviour::kBlindfolded ? "blindfolded" : "sighted";
}

bool parseUserBehaviour(const std::string& text, UserBehaviour& behaviour) {
  if (text == "blindfolded") {
    behaviour = UserBehaviour::kBlindfolded;
  } else if (text == "sighted") {
    behaviour = UserBehaviour::kSighted;
  } else {
    return false;
  }
  return true;
}

bool writeSamplesCsv(const std::string& path, const std::vector<TrialSample>& samples) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fputs(
      "t,x,y,theta,vx,vy,omega,cmd_vx,cmd_vy,cmd_omega,fx,fy,tau,clearance,slack,active_faces,"
      "solve_ms,fallback,guard\n",
      f);
  for (const TrialSample& s : samples) {
    std::fprintf(f,
                 "%.3f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.5f,%.4g,%d,"
                 "%.3f,%d,%.4g\n",
                 s.time_s, s.pose.x(), s.pose.y(), s.pose.z(), s.velocity.x(), s.velocity.y(),
                 s.velocity.z(), s.command.x(), s.command.y(), s.command.z(), s.wrench.x(),
                 s.wrench.y(), s.wrench.z(), s.clearance, s.slack, s.active_faces,
                 s.solve_time_ms, s.fallback ? 1 : 0, s.stoppable_fraction);
  }
  return std::fclose(f) == 0;
}

// The user's legs move with the walker: they are self hits, not obstacles (the OCP takes every
// point as static in the start frame, so a leg on the rear face would forbid turning and
// backing up). One box around both legs, 2 cm larger than the leg circles.
perception::FusionSettings trialFusionSettings(const CbmpcSettings& cbmpc, const LegModel& legs) {
  perception::FusionSettings fusion;
  fusion.footprint = cbmpc.footprint;
  fusion.max_points = cbmpc.ocp.max_obstacles;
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
    fusion.self_hit_boxes.push_back(box);
  }
  return fusion;
}

namespace {

int guardedFaces(const FootprintCbf& cbf, const PointList& points) {
  int mask = 0;
  for (const Point2& p : points) {
    if (cbf.barrier(p) < kGuardDistance) mask |= 1 << cbf.activeFace(p);
  }
  return mask;
}

}  // namespace

TrialResult runTrial(const WorldFile& world, const TrialSettings& s) {
  const bool blindfolded = s.behaviour == UserBehaviour::kBlindfolded;
  if (!world.has_goal) {
    throw std::invalid_argument("world '" + world.name + "' has no goal B");
  }
  if (!blindfolded && world.route.empty()) {
    throw std::invalid_argument("world '" + world.name + "' has no route for a sighted user");
  }
  const double period = s.cbmpc.ocp.step_s;
  constexpr int kSubsteps = 4;  // LiDARs and base at 40 Hz, the controller at 1 / T
  const double dt = period / kSubsteps;

  supervisor::SupervisorConfig config;
  config.controller = s.controller == ControllerKind::kCbmpc ? supervisor::ControllerKind::kCbmpc
                                                              : supervisor::ControllerKind::kAdmittance;
  config.cbmpc = s.cbmpc;
  config.admittance = s.admittance;
  config.supervisor = s.supervisor;
  config.timing = supervisor::TimingMode::kSimulated;
  config.latency_injection = s.latency_injection;
  config.latency_injection.seed = s.latency_injection.seed * 7919u + s.seed;
  const FootprintCbf cbf(s.cbmpc.footprint);
  const LegModel legs;
  config.fusion = trialFusionSettings(s.cbmpc, legs);
  supervisor::ControlPeriodSupervisor period_supervisor(config);
  LidarSim front(frontRightLidar(), s.seed * 2u + 1u);
  LidarSim rear(rearLeftLidar(), s.seed * 2u + 2u);
  SimulatedUserSettings user_settings = s.user;
  user_settings.seed = s.seed;
  const World& obstacles_world = world.world;
  const FootprintSettings footprint = s.cbmpc.footprint;
  SimulatedUser user =
      blindfolded
          ? SimulatedUser::blindfolded(user_settings, world.goal)
          : SimulatedUser::sighted(
                user_settings, world.route,
                [&obstacles_world, footprint](const WorldPose& pose, const Eigen::Vector2d& d) {
                  return clearanceAhead(obstacles_world, footprint, pose, d);
                });
  OmniBase base(s.base, s.cbmpc.footprint, world.start, s.start_time_s);

  TrialResult r;
  r.goal = world.goal;
  r.min_clearance = obstacles_world.clearance(base.pose(), footprint);
  double t = s.start_time_s;
  Wrench wrench = user.wrench(t, base.pose(), base.velocity());
  Input command = Input::Zero();
  std::vector<MetricSample> metric_samples;
  const int periods = static_cast<int>(std::ceil(s.timeout_s / period));
  const std::size_t expected = static_cast<std::size_t>(periods) * kSubsteps + 1;
  metric_samples.reserve(expected);
  if (s.record_samples) r.samples.reserve(expected);
  r.trajectory.reserve(static_cast<std::size_t>(periods));
  r.solve_times_ms.reserve(static_cast<std::size_t>(periods));

  const auto record = [&](const TrialSample& sample) {
    MetricSample m;
    m.time_s = sample.time_s;
    m.wrench = sample.wrench;
    m.velocity = sample.velocity;
    metric_samples.push_back(m);
    if (s.record_samples) r.samples.push_back(sample);
  };
  TrialSample sample;
  sample.pose = base.pose();
  sample.wrench = wrench;
  sample.clearance = r.min_clearance;
  record(sample);

  for (int k = 0; k < periods && !user.reachedGoal(); ++k) {
    // Simulated sensors are fresh, from their own frames, and the only publishers.
    const perception::LaserScan front_scan = front.scan(obstacles_world, base.pose(), legs, t);
    const perception::LaserScan rear_scan = rear.scan(obstacles_world, base.pose(), legs, t);
    supervisor::PeriodInput in;
    in.armed = true;
    in.tf_available = true;
    in.lidars[0].scan = &front_scan;
    in.lidars[0].mount = front.settings().mount;
    in.lidars[1].scan = &rear_scan;
    in.lidars[1].mount = rear.settings().mount;
    for (supervisor::LidarInput& lidar : in.lidars) {
      lidar.sequence = static_cast<std::uint64_t>(k) + 1;
      lidar.age_s = 0.0;
    }
    in.wrench = wrench;
    in.wrench_age_s = 0.0;
    in.measured_velocity = base.velocity();
    const supervisor::PeriodResult& period = period_supervisor.runPeriod(in);
    command = period.command;
    sample = TrialSample();
    sample.solve_time_ms = 1e3 * period.solve_time_s;
    r.solve_times_ms.push_back(sample.solve_time_ms);
    if (s.controller == ControllerKind::kCbmpc) {
      const double slack = period.step != nullptr && period.outcome != supervisor::PeriodOutcome::kDeadlineMissed
                               ? period.step->max_slack
                               : 0.0;
      r.max_slack = std::max(r.max_slack, slack);
      sample.slack = slack;
      sample.active_faces = guardedFaces(cbf, *period.obstacles);
      if (period.outcome == supervisor::PeriodOutcome::kControllerFallback) {
        ++r.fallbacks;
        sample.fallback = true;
        r.last_fallback = period.message;
      }
    }
    if (period.outcome == supervisor::PeriodOutcome::kDeadlineMissed) {
      ++r.deadline_misses;
      sample.deadline_missed = true;
      if (period.backup == supervisor::Backup::kShiftedPlan) ++r.shifted_plan_periods;
    }
    if (period.stoppable_fraction < 1.0) ++r.stopping_guard_periods;
    sample.stoppable_fraction = period.stoppable_fraction;
    if (period.backup == supervisor::Backup::kObstacleAwareBrake && !period.brake.keeps_floor) {
      ++r.brakes_below_floor;
    }
    sample.command = command;
    for (int j = 0; j < kSubsteps; ++j) {
      const WorldPose before = base.pose();
      base.step(obstacles_world, command, dt);
      t += dt;
      r.path_length += (base.pose().head<2>() - before.head<2>()).norm();
      sample.clearance = obstacles_world.clearance(base.pose(), footprint);
      r.min_clearance = std::min(r.min_clearance, sample.clearance);
      wrench = user.wrench(t, base.pose(), base.velocity());
      sample.time_s = t - s.start_time_s;
      sample.pose = base.pose();
      sample.velocity = base.velocity();
      sample.wrench = wrench;
      record(sample);
    }
    r.trajectory.push_back(base.pose());
  }
  r.reached_goal = user.reachedGoal();
  r.duration_s = t - s.start_time_s;
  r.collisions = base.collisions();
  r.final_distance_to_goal = (base.pose().head<2>() - world.goal).norm();
  if (metric_samples.size() >= 2) r.metrics = computeTrialMetrics(metric_samples);
  return r;
}

}  // namespace sim
}  // namespace iwander_cbmpc
