#include "iwander_cbmpc/core/input_watchdog.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>
#include <string>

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

const std::vector<SettingsField<WatchdogSettings>>& watchdogSettingsFields() {
  using S = WatchdogSettings;
  static const std::vector<SettingsField<S>> table = {
      {positiveField("scan_timeout_s", 1, "s", "-", "not in paper",
                     "a scan older than this (receipt or stamp) is stale"),
       IWANDER_FIELD_SCALAR(S, scan_timeout_s)},
      {positiveField("wrench_timeout_s", 1, "s", "-", "not in paper",
                     "a wrench older than this (receipt or stamp) is stale: brake"),
       IWANDER_FIELD_SCALAR(S, wrench_timeout_s)},
      {nonNegativeField("future_tolerance_s", 1, "s", "-", "not in paper",
                        "a stamp further ahead of the clock than this brakes"),
       IWANDER_FIELD_SCALAR(S, future_tolerance_s)},
      {realField("min_valid_beam_fraction", 1, "", 0.0, true, 1.0, false, "-", "not in paper",
                 "a scan with fewer REP 117 measurements leaves its LiDAR blind"),
       IWANDER_FIELD_SCALAR(S, min_valid_beam_fraction)},
      {positiveField("max_plausible_force", 1, "N", "-", "not in paper",
                     "a larger planar force (a fall, a fault) brakes"),
       IWANDER_FIELD_SCALAR(S, max_plausible_force)},
      {positiveField("max_plausible_torque", 1, "N m", "-", "not in paper",
                     "a larger torque brakes"),
       IWANDER_FIELD_SCALAR(S, max_plausible_torque)},
  };
  return table;
}

std::vector<SettingsViolation> WatchdogSettings::validate() const {
  std::vector<SettingsViolation> out;
  checkFields(watchdogSettingsFields(), *this, out);
  return out;
}

void PublisherMonitor::onMessage(const std::string& publisher, double now_s) {
  for (auto& heard : last_heard_) {
    if (heard.first == publisher) {
      heard.second = now_s;
      return;
    }
  }
  last_heard_.emplace_back(publisher, now_s);
}

std::string PublisherMonitor::conflict(double now_s) const {
  std::vector<std::string> recent;
  for (const auto& heard : last_heard_) {
    if (now_s - heard.second <= window_s_) recent.push_back(heard.first);
  }
  if (recent.size() < 2) return std::string();
  std::sort(recent.begin(), recent.end());
  std::string names = recent.front();
  for (std::size_t i = 1; i < recent.size(); ++i) {
    names += (i + 1 == recent.size() ? " and " : ", ") + recent[i];
  }
  return names;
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
  if (!h.input_origin_fault.empty()) {
    d.reason = "input from an unexpected source: " + h.input_origin_fault;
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
  if (!(h.wrench_force_n <= s.max_plausible_force && h.wrench_torque_nm <= s.max_plausible_torque)) {
    char buffer[128];
    std::snprintf(buffer, sizeof buffer,
                  "wrench implausible (%.0f N, %.1f N m): a fall or a sensor fault",
                  h.wrench_force_n, h.wrench_torque_nm);
    d.reason = buffer;
    return d;
  }
  const char* names[kLidarCount] = {"front-right scan", "rear-left scan"};
  std::array<bool, kLidarCount> lost{};
  std::array<std::string, kLidarCount> why;
  for (int l = 0; l < kLidarCount; ++l) {
    if (stale(h.scan_age_s[l], s.scan_timeout_s)) {
      lost[l] = true;
      why[l] = ageText(names[l], h.scan_age_s[l]);
    } else if (!h.scan_rejection[l].empty()) {
      lost[l] = true;
      why[l] = std::string(names[l]) + " rejected (" + h.scan_rejection[l] + ")";
    } else if (!(h.scan_valid_fraction[l] >= s.min_valid_beam_fraction)) {
      lost[l] = true;
      char buffer[96];
      std::snprintf(buffer, sizeof buffer, "%s blind (%.0f %% valid beams)", names[l],
                    100.0 * h.scan_valid_fraction[l]);
      why[l] = buffer;
    }
  }
  if (lost[0] && lost[1]) {
    d.reason = "both LiDARs lost: " + why[0] + ", " + why[1];
    return d;
  }
  if (lost[0] || lost[1]) {
    d.action = SafetyAction::kDegrade;
    d.lost_lidar = lost[0] ? 0 : 1;
    d.reason = why[d.lost_lidar] + ": motion toward its corner and turning are braked";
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
