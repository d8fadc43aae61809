// The walker's controller as a thin roscpp adapter: it converts messages, measures their ages,
// looks up the (fixed) sensor mounts, hands one period's inputs to the ROS-free supervisor
// (supervisor/control_period_supervisor.h) on a steady timer, and publishes the command,
// markers and diagnostics. No algorithm lives here.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <array>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"
#include "iwander_cbmpc/supervisor/status_narrator.h"
#include "marker_builder.h"
#include "node_config.h"
#include "rate_meter.h"

namespace iwander_cbmpc {
namespace ros_node {

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle nh, ros::NodeHandle private_nh);

 private:
  using SteadyTime = ros::SteadyTime;

  void onScan(int lidar, const ros::MessageEvent<sensor_msgs::LaserScan const>& event);
  void onWrench(const ros::MessageEvent<geometry_msgs::WrenchStamped const>& event);
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg);
  /// Publishes cbmpc/period: what this period decided, stamped with its ROS time.
  void publishPeriod(const ros::Time& stamp, const Input& command);
  /// One control period: step, publish, diagnostics.
  void onControlTick();

  // One control period; returns the command that goes to the motors (always finite).
  Input controlStep(const SteadyTime& now, SteadyClock::time_point period_start);
  /// Logs each change of what the supervisor did, and throttled repeats of faults.
  void report(const supervisor::PeriodResult& r);
  bool lookupMount(const std::string& frame, perception::MountPose& mount, std::string& why);
  /// The mount of `lidar` as fixed at its first lookup; a later transform that differs is a
  /// fault (described in `fault`), and the fixed one stays in use.
  void holdMount(int lidar, perception::MountPose& mount, std::string& fault);
  /// Who publishes the scans and the wrench: a conflict on any of them, or "".
  std::string publisherConflict(const SteadyTime& now) const;
  bool wrenchInBase(Wrench& wrench, std::string& why, std::string& origin_fault);
  void publishCommand(const Input& command);
  void produceDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  NodeConfig config_;
  bool armed_ = false;
  std::string not_armed_reason_;

  std::unique_ptr<supervisor::ControlPeriodSupervisor> supervisor_;
  MarkerBuilder markers_;

  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;

  std::array<ros::Subscriber, kLidarCount> scan_subs_;
  ros::Subscriber wrench_sub_;
  ros::Subscriber odom_sub_;
  ros::Publisher cmd_pub_;
  ros::Publisher marker_pub_;
  ros::Publisher cloud_pub_;
  ros::SteadyTimer control_timer_;      ///< the loop on the robot (steady clock)
  ros::Timer sim_control_timer_;        ///< the loop under /use_sim_time (the simulator's clock)
  ros::Publisher slack_pub_;
  ros::Publisher period_pub_;  ///< cbmpc/period: each period's action, outcome and command
  diagnostic_updater::Updater diagnostics_;

  std::array<sensor_msgs::LaserScan::ConstPtr, kLidarCount> last_scan_;
  /// last_scan_ converted once, on receipt, and its sequence (1, 2, ... per LiDAR).
  std::array<perception::LaserScan, kLidarCount> last_core_scan_;
  std::array<std::uint64_t, kLidarCount> scan_sequence_{};
  std::array<std::optional<SteadyTime>, kLidarCount> scan_received_;
  geometry_msgs::WrenchStamped::ConstPtr last_wrench_;
  std::optional<SteadyTime> wrench_received_;
  nav_msgs::Odometry::ConstPtr last_odom_;
  std::optional<SteadyTime> odom_received_;
  std::array<std::optional<perception::MountPose>, kLidarCount> fixed_mount_;
  /// The FT sensor's transform as fixed at its first lookup (it is bolted on, like the LiDARs).
  std::optional<geometry_msgs::Transform> fixed_ft_mount_;
  std::array<PublisherMonitor, kLidarCount> scan_publishers_;
  PublisherMonitor wrench_publishers_;
  /// What the last period saw of each scan (supervisor::PeriodResult).
  std::array<std::string, kLidarCount> scan_rejection_;
  std::array<double, kLidarCount> scan_valid_fraction_{{1.0, 1.0}};
  /// The most severe action decided since the last /diagnostics report, and why.
  SafetyAction worst_action_ = SafetyAction::kNormal;
  ros::Time last_ros_time_;  ///< of the previous control tick, to notice a clock jump back
  std::string worst_reason_;
  std::array<RateMeter, kLidarCount> scan_rate_;
  RateMeter wrench_rate_;
  RateMeter odom_rate_;

  Input command_ = Input::Zero();   // the last command sent
  SafetyDecision decision_;
  supervisor::PeriodOutcome outcome_ = supervisor::PeriodOutcome::kStopped;
  supervisor::Backup backup_ = supervisor::Backup::kNone;
  std::string last_logged_;  ///< action, outcome and backup of the last period logged
  std::deque<double> solve_times_ms_;
  std::deque<double> work_times_ms_;      // the period's work against the deadline
  std::deque<double> wrench_latency_ms_;  // wrench receipt -> command published, per period
  std::string last_fallback_;
  /// The console's account: each change of safety action or outcome, then a reminder every 5 s.
  supervisor::StatusNarrator narrator_{5.0};
  double last_slack_ = 0.0;
  double last_clearance_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no plan yet
  std::uint64_t non_finite_commands_ = 0;
};

}  // namespace ros_node
}  // namespace iwander_cbmpc
