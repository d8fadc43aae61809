#include "iwander_cbmpc/core/input_watchdog.h"

#include <cmath>
#include <cstdio>

namespace iwander_cbmpc {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapTwoPi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

int degreeBin(double angle) {
  const int bin = static_cast<int>(std::floor(wrapTwoPi(angle) * 180.0 / kPi));
  return bin >= 360 ? 0 : bin;
}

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
               ": motion toward its sector is braked";
    return d;
  }
  d.action = SafetyAction::kNormal;
  return d;
}

SectorCoverage::SectorCoverage(const std::array<double, kLidarCount>& mount_yaw, double fov_min,
                               double fov_max) {
  for (int l = 0; l < kLidarCount; ++l) {
    for (int bin = 0; bin < 360; ++bin) {
      const double angle = (bin + 0.5) * kPi / 180.0;
      // Angle of this base-frame direction in the sensor frame, as an offset from fov_min.
      const double offset = wrapTwoPi(angle - mount_yaw[l] - fov_min);
      covered_[l][bin] = offset <= (fov_max - fov_min);
    }
  }
}

bool SectorCoverage::onlyCoveredBy(int lidar, double angle) const {
  const int bin = degreeBin(angle);
  return covered_[lidar][bin] && !covered_[1 - lidar][bin];
}

Input SectorCoverage::limit(const Input& command, const Eigen::Vector2d& braked_planar,
                            int lost_lidar) const {
  if (lost_lidar < 0 || lost_lidar >= kLidarCount) return command;
  const Eigen::Vector2d v = command.head<2>();
  if (v.norm() < 1e-9) return command;
  if (!onlyCoveredBy(lost_lidar, std::atan2(v.y(), v.x()))) return command;
  return Input(braked_planar.x(), braked_planar.y(), command.z());
}

}  // namespace iwander_cbmpc
