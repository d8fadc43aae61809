// Input supervision: every stale, missing or implausible input maps to one named safety action,
// decided here and nowhere else. ROS-free: the node measures ages on the steady clock and hands
// them over; the decision and its reason come back.
//
//   situation                                   action    what the walker does
//   not armed (bad parameters, not configured)  kStop     zero command
//   TF of a mount or the FT sensor missing       kBrake    braking profile (core/braking.h)
//   an input from an unexpected source           kBrake    a second publisher on a safety
//   (InputHealth::input_origin_fault)                      topic, a LiDAR mount that moved
//   a stamp from the future                      kBrake
//   wrench stale or never received               kBrake    the user's intention is unknown
//   wrench implausible (beyond max force/torque) kBrake    a fall onto the support or a sensor
//                                                          fault: not an intention to follow
//   both LiDARs lost (stale or blind)            kBrake    the surroundings are unknown
//   one LiDAR lost (stale or blind)              kDegrade  CB-MPC runs on the other LiDAR's points;
//                                                          motion toward the lost LiDAR's corner
//                                                          and turning are braked (LostLidarGuard)
//   everything fresh                             kNormal
// A LiDAR is blind when its last scan has fewer than min_valid_beam_fraction valid beams
// (perception::validBeamFraction: returns within the scan's [range_min, range_max], -Inf and
// +Inf; not NaN, zeros, negatives or values beyond range_max), or was rejected as malformed: a
// fresh scan that sees nothing is no evidence of free space.
// The controller's own fallback (solver failure, invalid numbers) brakes as well; the node
// reports it next to this decision.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/settings_fields.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

constexpr int kLidarCount = 2;  ///< 0: front-right, 1: rear-left (paper Sec. II-A)

struct WatchdogSettings {
  /// A scan older than this is stale [s]: 4 periods of the 40 Hz LiDARs.
  double scan_timeout_s = 0.1;
  /// A wrench older than this is stale [s]: 2 control periods.
  double wrench_timeout_s = 0.2;
  /// A stamp more than this ahead of the node's clock is from the future [s].
  double future_tolerance_s = 0.05;
  /// A scan with fewer valid beams (see the file comment) than this fraction is blind [-]. Not
  /// in the paper.
  /// With half the beams of a 0.25 deg scan left, a surface is still sampled every 0.5 deg
  /// (4 cm at 5 m), far finer than the 0.10 m thinning.
  double min_valid_beam_fraction = 0.5;
  /// A planar force or a torque beyond these is implausible [N, N m]. Not in the paper: a
  /// person leaning on the trunk support to walk pushes tens of newtons (the simulated user
  /// at most 60 N); a few hundred is a fall onto the support or a fault.
  double max_plausible_force = 200.0;
  double max_plausible_torque = 40.0;

  /// The ranges of watchdogSettingsFields().
  std::vector<SettingsViolation> validate() const;
};

/// The field table of WatchdogSettings (core/settings_fields.h), keys as the node's watchdog/*
/// parameters without the prefix.
const std::vector<SettingsField<WatchdogSettings>>& watchdogSettingsFields();

enum class SafetyAction { kNormal, kDegrade, kBrake, kStop };
const char* toString(SafetyAction action);

/// What the node knows about its inputs at the start of a control period. Ages are measured on
/// the steady clock from the receipt of the last message; +infinity when none was received.
struct InputHealth {
  bool armed = false;
  std::string not_armed_reason;
  std::array<double, kLidarCount> scan_age_s{};
  /// Fraction of valid beams (perception::validBeamFraction) in the last scan of each LiDAR; 0
  /// for a scan the fusion rejected as malformed [-].
  std::array<double, kLidarCount> scan_valid_fraction{{1.0, 1.0}};
  /// Why the last scan of each LiDAR was rejected (a frame other than its mount's, a malformed
  /// scan); empty when it was not. A rejected scan leaves its LiDAR blind.
  std::array<std::string, kLidarCount> scan_rejection;
  double wrench_age_s = 0.0;
  /// Planar force norm and |torque| of the last wrench, base frame [N, N m].
  double wrench_force_n = 0.0;
  double wrench_torque_nm = 0.0;
  bool tf_available = false;
  /// Why an input cannot be trusted to come from its sensor (PublisherMonitor, a mount that
  /// moved after it was fixed); empty when nothing is wrong.
  std::string input_origin_fault;
  /// Header stamp minus the node's ROS time, largest over the inputs in use [s].
  double max_stamp_lead_s = 0.0;
};

struct SafetyDecision {
  SafetyAction action = SafetyAction::kStop;
  std::string reason;
  /// In kDegrade: the LiDAR that was lost (its exclusive sector is blocked); -1 otherwise.
  int lost_lidar = -1;
};

SafetyDecision decideSafetyAction(const WatchdogSettings& settings, const InputHealth& health);

/// Who publishes one safety input. ROS 1 has no authentication: any node on the master can
/// publish on a scan or wrench topic, and a second publisher's messages interleave with the
/// driver's. Two publishers heard within window_s of each other are a fault until only one
/// has been heard for window_s.
class PublisherMonitor {
 public:
  explicit PublisherMonitor(double window_s = 1.0) : window_s_(window_s) {}
  /// A message of `publisher` (its node name) arrived at now_s [s, any monotonic clock].
  void onMessage(const std::string& publisher, double now_s);
  /// Empty while at most one publisher was heard in the last window_s; else their names
  /// ("/driver and /intruder"), sorted.
  std::string conflict(double now_s) const;

 private:
  double window_s_;
  std::vector<std::pair<std::string, double>> last_heard_;  ///< publisher, when
};

/// What may still move while one LiDAR is lost. The other LiDAR cannot be trusted to see what
/// the lost one looked after: from the opposite corner, a wall ahead of the lost LiDAR's corner
/// appears only beyond the footprint's side, where it constrains the side face and not the
/// motion toward it (found in a loaded rostest, where the walker drove through such a wall).
/// So every planar motion with a component toward the lost LiDAR's corner is braked, and so is
/// the yaw rate (a turn sweeps that corner through space nobody sees); motion away from it, the
/// way out, stays free.
class LostLidarGuard {
 public:
  /// Mount positions (x, y) of the LiDARs in the base frame [m].
  explicit LostLidarGuard(const std::array<Eigen::Vector2d, kLidarCount>& mounts);

  /// True if planar velocity `v` has a component toward the corner of `lidar`.
  bool movesToward(int lidar, const Eigen::Vector2d& v) const;

  /// The command with its planar part replaced by `braked` (the braking profile) if it moves
  /// toward the lost LiDAR's corner, and its yaw rate by `braked_yaw`.
  Input limit(const Input& command, const Input& braked, int lost_lidar) const;

 private:
  std::array<Eigen::Vector2d, kLidarCount> directions_;
};

}  // namespace iwander_cbmpc
