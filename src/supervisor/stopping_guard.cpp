#include "iwander_cbmpc/supervisor/stopping_guard.h"

#include <algorithm>
#include <cmath>

#include "iwander_cbmpc/supervisor/obstacle_aware_brake.h"

namespace iwander_cbmpc {
namespace supervisor {

namespace {

// Longest stop rolled out [periods]: 1 m/s at the smallest deceleration the envelope allows
// stands well within it.
constexpr int kMaxStopPeriods = 100;
// A margin this far below the floor is the rollout's exact rotation against the OCP's Euler
// step (second order: 0.6 m x (0.02 rad)^2 / 2 = 0.12 mm at 0.2 rad/s), not an approach [m].
constexpr double kMarginTolerance = 2e-4;

}  // namespace

StoppingGuard::StoppingGuard(const CbmpcSettings& settings)
    : settings_(settings),
      cbf_(settings.footprint),
      corner_radius_(std::hypot(settings.footprint.half_length, settings.footprint.half_width)) {
  rollout_.reserve(kMaxStopPeriods + 1);
}

double StoppingGuard::reach(const Input& command) const {
  // How far any point of the footprint can travel while holding the command for a period and
  // stopping: (planar speed + corner radius x yaw rate) x (T + the longest channel's stop).
  const Eigen::Vector3d& decel = settings_.braking.deceleration;
  double stop_s = 0.0;
  for (int d = 0; d < 3; ++d) stop_s = std::max(stop_s, std::abs(command[d]) / decel[d]);
  return (std::hypot(command.x(), command.y()) + corner_radius_ * std::abs(command.z())) *
         (settings_.ocp.step_s + stop_s);
}

bool StoppingGuard::stoppable(const Input& command) {
  // Only the points this command's rollout can reach (a point h - reach above its floor cannot
  // fall below it).
  const double r = reach(command);
  near_.clear();
  near_floors_.clear();
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    if (candidate_h_[i] - r <= candidate_floors_[i]) {
      near_.push_back(candidates_[i]);
      near_floors_.push_back(candidate_floors_[i]);
    }
  }
  if (near_.empty()) return true;
  rollout_.clear();
  rollout_.push_back(command);
  if (!perChannelStop(command, settings_.braking.deceleration, settings_.ocp.step_s,
                      kMaxStopPeriods, rollout_)) {
    return false;
  }
  return rolloutMargin(cbf_, rollout_, settings_.ocp.step_s, near_, near_floors_,
                       -kMarginTolerance) >= -kMarginTolerance;
}

double StoppingGuard::stoppableFraction(const PointList& surface_points, const Input& command) {
  if (!command.allFinite()) return 0.0;
  const double r = reach(command);
  candidates_.clear();
  candidate_h_.clear();
  candidate_floors_.clear();
  for (const Point2& p : surface_points) {
    const double h = cbf_.barrier(p);
    if (!std::isfinite(h)) continue;  // the fusion hands over finite points only
    const double floor = std::min(h, settings_.ocp.safety_margin);
    if (h - r > floor) continue;  // out of reach of the whole command, so of any part of it
    candidates_.push_back(p);
    candidate_h_.push_back(h);
    candidate_floors_.push_back(floor);
  }
  if (stoppable(command)) return 1.0;
  double lo = 0.0;  // standing keeps every floor: the rollout never moves
  double hi = 1.0;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (stoppable(mid * command)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
