#include "iwander_cbmpc/supervisor/obstacle_aware_brake.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/braking.h"

namespace iwander_cbmpc {
namespace supervisor {

const char* toString(BrakeProfile profile) {
  switch (profile) {
    case BrakeProfile::kGentle: return "gentle";
    case BrakeProfile::kFirm: return "firm";
    case BrakeProfile::kPerChannel: return "per channel";
  }
  return "unknown";
}

namespace {

// A margin this far below zero is rounding, not an approach below the floor [m].
constexpr double kMarginTolerance = 1e-9;

}  // namespace

ObstacleAwareBrake::ObstacleAwareBrake(const CbmpcSettings& settings)
    : settings_(settings), cbf_(settings.footprint) {
  profile_.reserve(kMaxPeriods);
  floors_.reserve(static_cast<std::size_t>(std::max(settings.ocp.max_obstacles, 0)));
}

bool ObstacleAwareBrake::buildProfile(BrakeProfile profile, const Input& u1, const Input& u2) {
  profile_.clear();
  const double t = settings_.ocp.step_s;
  const Eigen::Vector3d& decel = settings_.braking.deceleration;
  if (profile == BrakeProfile::kGentle) {
    Input a = u1;
    Input b = u2;
    for (int k = 0; k < kMaxPeriods; ++k) {
      const Input u = brakingCommand(settings_.braking, a, b, t);
      profile_.push_back(u);
      if (u.isZero(0.0)) return true;
      b = a;
      a = u;
    }
    return false;
  }
  if (profile == BrakeProfile::kPerChannel) {
    return perChannelStop(u1, decel, t, kMaxPeriods, profile_);
  }
  // Firm: s falls by the scalar's deceleration limit each period (each channel |a_d| =
  // |u_d| rate <= decel_d).
  double scale_rate = HUGE_VAL;
  for (int d = 0; d < 3; ++d) {
    if (u1[d] != 0.0) scale_rate = std::min(scale_rate, decel[d] / std::abs(u1[d]));
  }
  for (int k = 1; k <= kMaxPeriods; ++k) {
    const Input u = std::max(0.0, 1.0 - k * t * scale_rate) * u1;
    profile_.push_back(u);
    if (u.isZero(0.0)) return true;
  }
  return false;
}

bool perChannelStop(const Input& u1, const Eigen::Vector3d& deceleration, double step_s,
                    int max_periods, InputSequence& out) {
  for (int k = 1; k <= max_periods; ++k) {
    Input u;
    for (int d = 0; d < 3; ++d) {
      const double speed = std::max(0.0, std::abs(u1[d]) - k * step_s * deceleration[d]);
      u[d] = std::copysign(speed, u1[d]);
    }
    out.push_back(u);
    if (u.isZero(0.0)) return true;
  }
  return false;
}

double rolloutMargin(const FootprintCbf& cbf, const InputSequence& commands, double step_s,
                     const PointList& points, const std::vector<double>& floors,
                     double stop_below) {
  double worst = std::numeric_limits<double>::infinity();
  if (points.empty()) return worst;
  const double dt = step_s / kRolloutSubsteps;
  State x = State::Zero();
  for (const Input& u : commands) {
    for (int j = 0; j < kRolloutSubsteps; ++j) {
      // Zero-order hold: the body velocity u for dt, rotated at the substep's mid heading.
      const double mid = x.z() + 0.5 * dt * u.z();
      const double c = std::cos(mid);
      const double s = std::sin(mid);
      x += dt * State(c * u.x() - s * u.y(), s * u.x() + c * u.y(), u.z());
      for (std::size_t i = 0; i < points.size(); ++i) {
        const double h = cbf.barrier(FootprintCbf::bodyFramePoint(x, points[i]));
        worst = std::min(worst, h - floors[i]);
      }
      if (worst < stop_below) return worst;
    }
  }
  return worst;
}

BrakeDecision ObstacleAwareBrake::decide(const PointList& points, const Input& previous,
                                         const Input& previous2) {
  const Input& limit = settings_.ocp.input_limit;
  const auto clamp = [&](const Input& u) {
    Input c = u;
    for (int d = 0; d < 3; ++d) c[d] = std::isfinite(u[d]) ? std::clamp(u[d], -limit[d], limit[d]) : 0.0;
    return c;
  };
  const Input u1 = clamp(previous);
  const Input u2 = clamp(previous2);
  floors_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    floors_[i] = restFloor(cbf_, points[i], settings_.ocp);
  }
  BrakeDecision best;
  best.min_margin = -std::numeric_limits<double>::infinity();
  best.keeps_floor = false;
  for (BrakeProfile p : {BrakeProfile::kGentle, BrakeProfile::kFirm, BrakeProfile::kPerChannel}) {
    const bool stands = buildProfile(p, u1, u2);
    if (profile_.empty()) continue;
    const double m = stands ? rolloutMargin(cbf_, profile_, settings_.ocp.step_s, points, floors_)
                            : -std::numeric_limits<double>::infinity();
    if (m > best.min_margin || !(best.min_margin > -HUGE_VAL)) {
      best.command = profile_.front();
      best.profile = p;
      best.min_margin = m;
      best.stop_time_s = static_cast<double>(profile_.size()) * settings_.ocp.step_s;
    }
    if (stands && m >= -kMarginTolerance) {
      best.command = profile_.front();
      best.profile = p;
      best.min_margin = m;
      best.keeps_floor = true;
      best.stop_time_s = static_cast<double>(profile_.size()) * settings_.ocp.step_s;
      return best;
    }
  }
  return best;
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
