#include "iwander_cbmpc/sim/simulated_user.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) { return std::remainder(a, 2.0 * kPi); }

Eigen::Vector2d limitNorm(const Eigen::Vector2d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector2d(v * (limit / n)) : v;
}

Eigen::Vector2d rotate(double theta, const Eigen::Vector2d& v) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

void check(std::vector<SettingsViolation>& out, const char* field, double v, bool holds,
           const char* why) {
  // Written as "holds" so that NaN, which fails every comparison, is always reported.
  if (holds && std::isfinite(v)) return;
  std::ostringstream os;
  os << "is " << v << ", " << why;
  out.push_back({std::string("user.") + field, os.str()});
}

}  // namespace

std::vector<SettingsViolation> SimulatedUserSettings::validate() const {
  std::vector<SettingsViolation> out;
  const auto positive = [&out](const char* field, double v, const char* unit) {
    check(out, field, v, v > 0.0, (std::string("must be finite and > 0 ") + unit).c_str());
  };
  const auto nonNegative = [&out](const char* field, double v, const char* unit) {
    check(out, field, v, v >= 0.0, (std::string("must be finite and >= 0 ") + unit).c_str());
  };
  positive("mass", mass, "[kg]");
  positive("preferred_speed", preferred_speed, "[m/s]");
  positive("velocity_gain", velocity_gain, "[N s/m]");
  nonNegative("damping_compensation", damping_compensation, "[N s/m]");
  nonNegative("heading_gain", heading_gain, "[N m/rad]");
  positive("max_force", max_force, "[N]");
  nonNegative("max_torque", max_torque, "[N m]");
  nonNegative("reaction_delay_s", reaction_delay_s, "[s]");
  nonNegative("force_noise_std", force_noise_std, "[N]");
  nonNegative("torque_noise_std", torque_noise_std, "[N m]");
  positive("goal_tolerance", goal_tolerance, "[m]");
  positive("waypoint_tolerance", waypoint_tolerance, "[m]");
  positive("slowdown_distance", slowdown_distance, "[m]");
  nonNegative("clearance_stop", clearance_stop, "[m]");
  check(out, "clearance_slow", clearance_slow,
        clearance_slow > clearance_stop || !std::isfinite(clearance_stop),
        "must be finite and > clearance_stop [m]");
  check(out, "blocked_speed_ratio", blocked_speed_ratio,
        blocked_speed_ratio > 0.0 && blocked_speed_ratio < 1.0, "must be in (0, 1)");
  positive("blocked_time_s", blocked_time_s, "[s]");
  nonNegative("probe_amplitude", probe_amplitude, "[m/s]");
  positive("probe_duration_s", probe_duration_s, "[s]");
  check(out, "probe_forward_ratio", probe_forward_ratio,
        probe_forward_ratio >= 0.0 && probe_forward_ratio <= 1.0, "must be in [0, 1]");
  nonNegative("probe_progress_m", probe_progress_m, "[m]");
  nonNegative("backup_speed", backup_speed, "[m/s]");
  positive("backup_duration_s", backup_duration_s, "[s]");
  check(out, "backup_turn_rad", backup_turn_rad, std::abs(backup_turn_rad) <= kPi,
        "must be finite and in [-pi, pi] [rad]");
  nonNegative("gait_force_amplitude", gait_force_amplitude, "[N]");
  positive("gait_frequency_hz", gait_frequency_hz, "[Hz]");
  check(out, "gait_phase_rad", gait_phase_rad, true, "must be finite [rad]");
  return out;
}

SimulatedUser SimulatedUser::sighted(const SimulatedUserSettings& settings,
                                     std::vector<Point2> waypoints,
                                     ClearanceAhead clearance_ahead) {
  return SimulatedUser(settings, std::move(waypoints), std::move(clearance_ahead), false);
}

SimulatedUser SimulatedUser::blindfolded(const SimulatedUserSettings& settings,
                                         const Point2& goal) {
  return SimulatedUser(settings, {goal}, ClearanceAhead(), true);
}

SimulatedUser::SimulatedUser(const SimulatedUserSettings& settings, std::vector<Point2> waypoints,
                             ClearanceAhead clearance_ahead, bool blindfolded)
    : settings_(settings),
      waypoints_(std::move(waypoints)),
      clearance_ahead_(std::move(clearance_ahead)),
      blindfolded_(blindfolded),
      rng_(settings.seed) {
  const auto violations = settings_.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid simulated user settings: " + describe(violations));
  }
  if (waypoints_.empty()) throw std::invalid_argument("simulated user: no waypoint");
  for (const Point2& w : waypoints_) {
    if (!w.allFinite()) throw std::invalid_argument("simulated user: non-finite waypoint");
  }
}

void SimulatedUser::reset() {
  rng_.seed(settings_.seed);
  normal_.reset();
  started_ = false;
  last_time_s_ = 0.0;
  mode_ = Mode::kWalking;
  waypoint_ = 0;
  intention_.setZero();
  force_.setZero();
  torque_ = 0.0;
  blocked_s_ = 0.0;
  probe_start_s_ = 0.0;
  probe_start_distance_ = 0.0;
  probe_count_ = 0;
  failed_probes_in_row_ = 0;
  backup_start_s_ = 0.0;
  backup_count_ = 0;
  last_heading_ = 0.0;
}

double SimulatedUser::remainingPath(const Point2& position) const {
  double length = (waypoints_[waypoint_] - position).norm();
  for (std::size_t k = waypoint_ + 1; k < waypoints_.size(); ++k) {
    length += (waypoints_[k] - waypoints_[k - 1]).norm();
  }
  return length;
}

void SimulatedUser::wish(double time_s, const WorldPose& pose, Eigen::Vector2d& velocity,
                         double& heading, bool& has_heading) {
  const Point2 position = pose.head<2>();
  velocity.setZero();
  has_heading = false;
  if (mode_ == Mode::kReached) return;

  while (waypoint_ + 1 < waypoints_.size() &&
         (waypoints_[waypoint_] - position).norm() < settings_.waypoint_tolerance) {
    ++waypoint_;
  }
  const Eigen::Vector2d to_target = waypoints_[waypoint_] - position;
  const double distance = to_target.norm();
  if (waypoint_ + 1 == waypoints_.size() && distance < settings_.goal_tolerance) {
    mode_ = Mode::kReached;
    return;
  }
  const Eigen::Vector2d direction = to_target / distance;  // distance >= goal_tolerance > 0
  heading = std::atan2(direction.y(), direction.x());
  has_heading = true;
  const double path_scale = std::min(1.0, remainingPath(position) / settings_.slowdown_distance);
  double speed = settings_.preferred_speed * path_scale;

  if (!blindfolded_) {
    const double clearance = clearance_ahead_ ? clearance_ahead_(pose, direction)
                                              : std::numeric_limits<double>::infinity();
    // NaN from the caller counts as "cannot see": stop rather than walk on.
    double clear_scale = 0.0;
    if (clearance >= settings_.clearance_slow) {
      clear_scale = 1.0;
    } else if (clearance > settings_.clearance_stop) {
      clear_scale = (clearance - settings_.clearance_stop) /
                    (settings_.clearance_slow - settings_.clearance_stop);
    }
    // A person turns toward where they are going before walking there: the forward wish
    // fades with the heading error and is zero at 90 deg and beyond.
    const double turn_scale = std::max(0.0, std::cos(wrapAngle(heading - pose.z())));
    velocity = speed * clear_scale * turn_scale * direction;
    return;
  }

  if (mode_ == Mode::kBackingUp) {
    if (time_s - backup_start_s_ >= settings_.backup_duration_s) {
      mode_ = Mode::kWalking;
      blocked_s_ = 0.0;
    } else {
      // Back out of the pocket, turned away from the way that was blocked: the next push
      // toward B then starts from another heading and place.
      const double side = (backup_count_ % 2 == 1) ? 1.0 : -1.0;
      heading = wrapAngle(heading + side * settings_.backup_turn_rad);
      velocity = -settings_.backup_speed * direction;
      return;
    }
  }
  if (mode_ == Mode::kProbing) {
    const double since = time_s - probe_start_s_;
    if (since >= settings_.probe_duration_s) {
      const bool failed = probe_start_distance_ - distance < settings_.probe_progress_m;
      failed_probes_in_row_ = failed ? failed_probes_in_row_ + 1 : 0;
      blocked_s_ = 0.0;
      if (failed_probes_in_row_ >= 2) {
        failed_probes_in_row_ = 0;
        mode_ = Mode::kBackingUp;
        backup_start_s_ = time_s;
        ++backup_count_;
        const double side = (backup_count_ % 2 == 1) ? 1.0 : -1.0;
        heading = wrapAngle(heading + side * settings_.backup_turn_rad);
        velocity = -settings_.backup_speed * direction;
        return;
      }
      mode_ = Mode::kWalking;
    } else {
      // A person who meets an unseen obstacle sidesteps one way and keeps going that way for a
      // while; alternating within one episode would cancel out and never get around it. The
      // episodes alternate: the first to the left, the next to the right, and so on.
      const double side = (probe_count_ % 2 == 1) ? 1.0 : -1.0;
      const double lateral = side * settings_.probe_amplitude;
      const Eigen::Vector2d left(-direction.y(), direction.x());
      speed = std::min(speed, settings_.probe_forward_ratio * settings_.preferred_speed);
      velocity = speed * direction + lateral * left;
      return;
    }
  }
  velocity = speed * direction;
}

Wrench SimulatedUser::wrench(double time_s, const Eigen::Vector3d& walker_pose_world,
                             const Input& walker_velocity_body) {
  const double dt = started_ ? std::max(0.0, time_s - last_time_s_) : 0.0;
  if (!started_ || time_s > last_time_s_) last_time_s_ = time_s;
  const double theta = walker_pose_world.z();
  const Eigen::Vector2d walker_velocity = rotate(theta, walker_velocity_body.head<2>());

  // Blocked: judged on the walker's progress along what the user intended over the last
  // interval, before the wish of this call changes the intention.
  if (blindfolded_ && started_ && mode_ == Mode::kWalking) {
    const double intended = intention_.norm();
    const bool blocked = intended > 0.0 &&
                         walker_velocity.dot(intention_) <
                             settings_.blocked_speed_ratio * intended * intended;
    blocked_s_ = blocked ? blocked_s_ + dt : 0.0;
    if (blocked_s_ >= settings_.blocked_time_s) {
      mode_ = Mode::kProbing;
      probe_start_s_ = time_s;
      probe_start_distance_ = (waypoints_.back() - walker_pose_world.head<2>()).norm();
      ++probe_count_;
      blocked_s_ = 0.0;
    }
  }

  Eigen::Vector2d wished;
  double heading = last_heading_;
  bool has_heading = false;
  wish(time_s, walker_pose_world, wished, heading, has_heading);
  if (has_heading) last_heading_ = heading;

  if (!started_) {
    intention_ = wished;
    started_ = true;
  } else {
    const double max_change = settings_.max_force / settings_.mass * dt;
    intention_ += limitNorm(wished - intention_, max_change);
  }

  const Eigen::Vector2d target_force = limitNorm(
      settings_.velocity_gain * (intention_ - walker_velocity) +
          settings_.damping_compensation * intention_,
      settings_.max_force);
  const double target_torque =
      has_heading ? std::clamp(settings_.heading_gain * wrapAngle(heading - theta),
                               -settings_.max_torque, settings_.max_torque)
                  : 0.0;
  const double follow = settings_.reaction_delay_s > 0.0
                            ? 1.0 - std::exp(-dt / settings_.reaction_delay_s)
                            : 1.0;
  force_ += follow * (target_force - force_);
  torque_ += follow * (target_torque - torque_);

  Eigen::Vector2d force = force_;
  double torque = torque_;
  if (settings_.gait_force_amplitude > 0.0) {
    const double phase = 2.0 * kPi * settings_.gait_frequency_hz * time_s + settings_.gait_phase_rad;
    const Eigen::Vector2d ripple_body(settings_.gait_force_amplitude * std::sin(phase),
                                      settings_.gait_force_amplitude * std::sin(0.5 * phase));
    force += rotate(theta, ripple_body);
  }
  if (settings_.force_noise_std > 0.0) {
    force.x() += settings_.force_noise_std * normal_(rng_);
    force.y() += settings_.force_noise_std * normal_(rng_);
  }
  if (settings_.torque_noise_std > 0.0) torque += settings_.torque_noise_std * normal_(rng_);
  force = limitNorm(force, settings_.max_force);
  torque = std::clamp(torque, -settings_.max_torque, settings_.max_torque);

  const Eigen::Vector2d base = PointWorld::toBaseFrame(walker_pose_world, force);
  return Wrench(base.x(), base.y(), torque);
}

}  // namespace sim
}  // namespace iwander_cbmpc
