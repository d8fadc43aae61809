#include "iwander_cbmpc/core/input_watchdog.h"

#include <cmath>
#include <cstdio>

namespace iwander_cbmpc {
namespace {

bool stale(double age, double timeout) { return !(age <= timeout); }  // NaN counts as stale

std::string ageText(const char* what, double age) {
  char buffer[96];
  if (std::isinf(age)) {
    std::snprintf(buffer, sizeof buffer, "%s never received", what);
  } else {
    std::snprintf(buffer, sizeof buffer, "%s stale (%.3f s old)", what, age);
  }
  return buffer;
}

}  // namespace

const char* toString(SafetyAction action) {
  switch (action) {
    case SafetyAction::kNormal: return "normal";
    case SafetyAction::kDegrade: return "degrade";
    case SafetyAction::kBrake: return "brake";
    case SafetyAction::kStop: return "stop";
  }
  return "unknown";
}

std::vector<SettingsViolation> WatchdogSettings::validate() const {
  std::vector<SettingsViolation> out;
  const auto positive = [&](const char* key, double v) {
    if (!(std::isfinite(v) && v > 0.0)) out.push_back({key, "must be finite and > 0 [s]"});
  };
  positive("scan_timeout_s", scan_timeout_s);
  positive("wrench_timeout_s", wrench_timeout_s);
  if (!(std::isfinite(future_tolerance_s) && future_tolerance_s >= 0.0)) {
    out.push_back({"future_tolerance_s", "must be finite and >= 0 [s]"});
  }
  return out;
}

SafetyDecision decideSafetyAction(const WatchdogSettings& s, const InputHealth& h) {
  SafetyDecision d;
  if (!h.armed) {
    d.action = SafetyAction::kStop;
    d.reason = "not armed: " + h.not_armed_reason;
    return d;
  }
  d.action = SafetyAction::kBrake;
  if (!h.tf_available) {
    d.reason = "transform of a sensor mount missing";
    return d;
  }
  if (!(h.max_stamp_lead_s <= s.future_tolerance_s)) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "stamp %.3f s in the future", h.max_stamp_lead_s);
    d.reason = buffer;
    return d;
  }
  if (stale(h.wrench_age_s, s.wrench_timeout_s)) {
    d.reason = ageText("wrench", h.wrench_age_s);
    return d;
  }
  const bool lost0 = stale(h.scan_age_s[0], s.scan_timeout_s);
  const bool lost1 = stale(h.scan_age_s[1], s.scan_timeout_s);
  if (lost0 && lost1) {
    d.reason = "both LiDARs lost: " + ageText("front-right scan", h.scan_age_s[0]) + ", " +
               ageText("rear-left scan", h.scan_age_s[1]);
    return d;
  }
  if (lost0 || lost1) {
    d.action = SafetyAction::kDegrade;
    d.lost_lidar = lost0 ? 0 : 1;
    d.reason = ageText(lost0 ? "front-right scan" : "rear-left scan",
                       h.scan_age_s[d.lost_lidar]) +
               ": motion toward its corner and turning are braked";
    return d;
  }
  d.action = SafetyAction::kNormal;
  return d;
}

LostLidarGuard::LostLidarGuard(const std::array<Eigen::Vector2d, kLidarCount>& mounts) {
  for (int l = 0; l < kLidarCount; ++l) {
    const double n = mounts[l].norm();
    directions_[l] = n > 1e-9 ? Eigen::Vector2d(mounts[l] / n) : Eigen::Vector2d::Zero();
  }
}

bool LostLidarGuard::movesToward(int lidar, const Eigen::Vector2d& v) const {
  return directions_[lidar].dot(v) > 1e-9;
}

Input LostLidarGuard::limit(const Input& command, const Input& braked, int lost_lidar) const {
  if (lost_lidar < 0 || lost_lidar >= kLidarCount) return command;
  Input out = command;
  // A mount at the centre gives no direction: then nothing planar is trusted either.
  const bool centred = directions_[lost_lidar].isZero();
  if (centred || movesToward(lost_lidar, command.head<2>())) out.head<2>() = braked.head<2>();
  out.z() = braked.z();
  return out;
}

}  // namespace iwander_cbmpc
