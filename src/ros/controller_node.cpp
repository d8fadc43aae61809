#include "controller_node.h"

#include <geometry_msgs/Twist.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "conversions.h"
#include "iwander_cbmpc/core/braking.h"
#include "parameter_loader.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

constexpr std::size_t kSolveTimeWindow = 600;  // one minute at 10 Hz, for p50 / p99
constexpr double kOdometryTimeout = 0.2;        // older odometry: use the last command [s]

double percentile(std::deque<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::ceil(q * (v.size() - 1)))];
}

double ageOf(const std::optional<ros::SteadyTime>& received, const ros::SteadyTime& now) {
  return received ? (now - *received).toSec() : std::numeric_limits<double>::infinity();
}

}  // namespace

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh),
      private_nh_(private_nh),
      markers_(FootprintSettings(), "base_link", 0.5),
      tf_listener_(tf_buffer_) {
  LoadResult loaded = loadNodeConfig(private_nh_);
  config_ = loaded.config;
  ROS_INFO_STREAM("iwander_cbmpc controller: effective configuration");
  for (const std::string& line : loaded.effective) ROS_INFO_STREAM("  " << line);
  if (loaded.errors.empty()) {
    try {
      cbmpc_ = std::make_unique<CbmpcController>(config_.cbmpc);
      baseline_ = std::make_unique<VariableAdmittance>(config_.admittance_baseline,
                                                       config_.cbmpc.footprint,
                                                       config_.cbmpc.ocp.input_limit);
      fusion_ = std::make_unique<perception::ScanFusion>(config_.fusion);
      armed_ = true;
    } catch (const std::exception& e) {
      loaded.errors.push_back(e.what());
    }
  }
  for (const std::string& e : loaded.errors) {
    if (!not_armed_reason_.empty()) not_armed_reason_ += "; ";
    not_armed_reason_ += e;
  }
  if (!armed_) {
    ROS_ERROR_STREAM("iwander_cbmpc controller NOT ARMED (publishing zero): " << not_armed_reason_);
  }
  markers_ = MarkerBuilder(config_.cbmpc.footprint, config_.base_frame, 0.5);

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("cbmpc/markers", 1);
  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("cbmpc/fused_cloud", 1);
  slack_pub_ = nh_.advertise<std_msgs::Float64>("cbmpc/max_slack", 1);
  // TCP_NODELAY: with Nagle's algorithm the tail of a 9 kB scan can wait for a delayed ACK
  // (tens of ms); a control loop wants its inputs as soon as they are sent (seen in the
  // simulator's lockstep, where scans arrived 150-400 ms behind the clock on an idle machine).
  const ros::TransportHints no_delay = ros::TransportHints().tcpNoDelay();
  using ScanEvent = ros::MessageEvent<sensor_msgs::LaserScan const>;
  const char* scan_topics[kLidarCount] = {"scan_front_right", "scan_rear_left"};
  for (int l = 0; l < kLidarCount; ++l) {
    scan_subs_[l] = nh_.subscribe<sensor_msgs::LaserScan, const ScanEvent&>(
        scan_topics[l], 1,
        boost::function<void(const ScanEvent&)>([this, l](const ScanEvent& e) { onScan(l, e); }),
        ros::VoidConstPtr(), no_delay);
  }
  wrench_sub_ = nh_.subscribe("wrench", 1, &ControllerNode::onWrench, this, no_delay);
  odom_sub_ = nh_.subscribe("odom", 1, &ControllerNode::onOdometry, this, no_delay);

  diagnostics_.setHardwareID("iwander_cbmpc");
  diagnostics_.add("controller", this, &ControllerNode::produceDiagnostics);

  // On the robot the loop runs on the steady clock: a jumping ROS clock must not stop it.
  // Under /use_sim_time the simulator's clock is the time the world moves in (it may run
  // faster than real time), so the loop follows it: one step per period T of simulated time.
  const double rate = config_.rate_hz > 0.0 && std::isfinite(config_.rate_hz) ? config_.rate_hz
                                                                                : 10.0;
  if (ros::Time::isSimTime()) {
    sim_control_timer_ = nh_.createTimer(ros::Duration(1.0 / rate),
                                         [this](const ros::TimerEvent&) { onControlTick(); });
  } else {
    control_timer_ = nh_.createSteadyTimer(
        ros::WallDuration(1.0 / rate), [this](const ros::SteadyTimerEvent&) { onControlTick(); });
  }
}

void ControllerNode::onScan(int lidar, const ros::MessageEvent<sensor_msgs::LaserScan const>& event) {
  const sensor_msgs::LaserScan::ConstPtr& msg = event.getConstMessage();
  last_scan_[lidar] = msg;
  scan_received_[lidar] = ros::SteadyTime::now();
  scan_publishers_[lidar].onMessage(event.getPublisherName(), scan_received_[lidar]->toSec());
  scan_valid_fraction_[lidar] = validBeamFraction(*msg);
  scan_rate_[lidar].tick(*scan_received_[lidar]);
}

void ControllerNode::onWrench(const ros::MessageEvent<geometry_msgs::WrenchStamped const>& event) {
  last_wrench_ = event.getConstMessage();
  wrench_received_ = ros::SteadyTime::now();
  wrench_publishers_.onMessage(event.getPublisherName(), wrench_received_->toSec());
  wrench_rate_.tick(*wrench_received_);
}

void ControllerNode::onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
  last_odom_ = msg;
  odom_received_ = ros::SteadyTime::now();
  odom_rate_.tick(*odom_received_);
}

bool ControllerNode::lookupMount(const std::string& frame, perception::MountPose& mount,
                                 std::string& why) {
  try {
    mount = toMount(tf_buffer_.lookupTransform(config_.base_frame, frame, ros::Time(0)).transform);
    return true;
  } catch (const tf2::TransformException& e) {
    why = e.what();
    return false;
  }
}

void ControllerNode::holdMount(int lidar, perception::MountPose& mount, std::string& fault) {
  // The mounts are bolted on: robot.launch publishes them on /tf_static. Any node may publish
  // a /tf for the same frames, and tf2 serves the newest, so a later transform that differs
  // from the first is not believed.
  constexpr double kMountTolerance = 1e-3;  // [m], [rad]
  if (!fixed_mount_[lidar]) {
    fixed_mount_[lidar] = mount;
    return;
  }
  const perception::MountPose& fixed = *fixed_mount_[lidar];
  const bool moved = !(std::abs(mount.x - fixed.x) <= kMountTolerance &&
                       std::abs(mount.y - fixed.y) <= kMountTolerance &&
                       std::abs(mount.z - fixed.z) <= kMountTolerance &&
                       std::abs(std::remainder(mount.yaw - fixed.yaw, 2.0 * M_PI)) <= kMountTolerance);
  if (moved && fault.empty()) {
    std::ostringstream why;
    why << "mount of " << config_.lidar_frames[lidar] << " moved to (" << mount.x << ", "
        << mount.y << ", yaw " << mount.yaw << ") from (" << fixed.x << ", " << fixed.y
        << ", yaw " << fixed.yaw << ")";
    fault = why.str();
  }
  mount = fixed;
}

std::string ControllerNode::publisherConflict(const SteadyTime& now) const {
  const char* topics[kLidarCount] = {"scan_front_right", "scan_rear_left"};
  for (int l = 0; l < kLidarCount; ++l) {
    const std::string names = scan_publishers_[l].conflict(now.toSec());
    if (!names.empty()) return std::string(topics[l]) + " published by " + names;
  }
  const std::string names = wrench_publishers_.conflict(now.toSec());
  return names.empty() ? std::string() : "wrench published by " + names;
}

// The FT sensor's wrench about the base origin in the base frame (conversions.h).
bool ControllerNode::wrenchInBase(Wrench& wrench, std::string& why) {
  const std::string& frame = last_wrench_->header.frame_id;
  if (frame.empty() || frame == config_.base_frame) {
    wrench = ros_node::wrenchInBase(last_wrench_->wrench, nullptr);
    return true;
  }
  try {
    const auto t = tf_buffer_.lookupTransform(config_.base_frame, frame, ros::Time(0));
    wrench = ros_node::wrenchInBase(last_wrench_->wrench, &t.transform);
    return true;
  } catch (const tf2::TransformException& e) {
    why = e.what();
    return false;
  }
}

Input ControllerNode::brake() const {
  return brakingCommand(config_.cbmpc.braking, command_, command2_, config_.cbmpc.ocp.step_s);
}

Input ControllerNode::controlStep(const SteadyTime& now) {
  InputHealth health;
  health.armed = armed_;
  health.not_armed_reason = not_armed_reason_;
  // A message is as old as the older of its receipt (steady clock) and its stamp (ROS clock):
  // a starved node must not act on a scan taken long before it got to it. Under
  // /use_sim_time the world moves only with the simulated clock (a simulator may pause it to
  // wait for this node), so wall-clock receipt ages mean nothing there: the stamp alone
  // counts, unless it is zero.
  const double ros_now = ros::Time::now().toSec();
  const bool sim_time = ros::Time::isSimTime();
  const auto messageAge = [&](const std::optional<SteadyTime>& received,
                              const std_msgs::Header* header) {
    const bool stamped = header != nullptr && !header->stamp.isZero();
    const double stamp_age = stamped ? ros_now - header->stamp.toSec() : 0.0;
    if (sim_time && stamped) return stamp_age;
    return std::max(ageOf(received, now), stamp_age);
  };
  for (int l = 0; l < kLidarCount; ++l) {
    health.scan_age_s[l] =
        messageAge(scan_received_[l], last_scan_[l] ? &last_scan_[l]->header : nullptr);
  }
  health.wrench_age_s =
      messageAge(wrench_received_, last_wrench_ ? &last_wrench_->header : nullptr);

  std::array<perception::MountPose, kLidarCount> mounts;
  std::string tf_error;
  health.tf_available = armed_;
  health.input_origin_fault = publisherConflict(now);
  for (int l = 0; armed_ && l < kLidarCount; ++l) {
    health.tf_available = health.tf_available && lookupMount(config_.lidar_frames[l], mounts[l], tf_error);
    if (health.tf_available) holdMount(l, mounts[l], health.input_origin_fault);
  }
  if (!health.input_origin_fault.empty()) {
    ROS_ERROR_STREAM_THROTTLE(1.0, "input from an unexpected source: " << health.input_origin_fault);
  }
  Wrench wrench = Wrench::Zero();
  if (armed_ && health.tf_available && last_wrench_) {
    health.tf_available = wrenchInBase(wrench, tf_error);
  }
  for (int l = 0; health.tf_available && l < kLidarCount; ++l) {
    // A scan from another frame than its LiDAR's mount, or one the fusion would reject, is no
    // view at all: the LiDAR is blind this period, and the reason is named.
    if (!last_scan_[l]) continue;
    scan_rejection_[l] = frameMismatch(last_scan_[l]->header.frame_id, config_.lidar_frames[l]);
    if (scan_rejection_[l].empty()) {
      const perception::ScanError error = fusion_->check(toScan(*last_scan_[l]), mounts[l]);
      if (error != perception::ScanError::kOk) scan_rejection_[l] = perception::toString(error);
    }
    if (scan_rejection_[l].empty()) continue;
    scan_valid_fraction_[l] = 0.0;
    if (rejection_counted_[l] != last_scan_[l].get()) {
      rejection_counted_[l] = last_scan_[l].get();
      ++scans_rejected_[l];
      ROS_WARN_STREAM_THROTTLE(1.0, "scan of " << config_.lidar_frames[l]
                                                << " rejected: " << scan_rejection_[l]);
    }
  }
  health.scan_valid_fraction = scan_valid_fraction_;
  health.scan_rejection = scan_rejection_;
  health.wrench_force_n = std::hypot(wrench.x(), wrench.y());
  health.wrench_torque_nm = std::abs(wrench.z());
  health.max_stamp_lead_s = -std::numeric_limits<double>::infinity();
  for (int l = 0; l < kLidarCount; ++l) {
    if (last_scan_[l]) {
      health.max_stamp_lead_s =
          std::max(health.max_stamp_lead_s, last_scan_[l]->header.stamp.toSec() - ros_now);
    }
  }
  if (last_wrench_) {
    health.max_stamp_lead_s =
        std::max(health.max_stamp_lead_s, last_wrench_->header.stamp.toSec() - ros_now);
  }
  // Odometry is optional, but one from the future says the clocks disagree, as any other input.
  if (last_odom_ && messageAge(odom_received_, nullptr) <= kOdometryTimeout) {
    health.max_stamp_lead_s =
        std::max(health.max_stamp_lead_s, last_odom_->header.stamp.toSec() - ros_now);
  }
  decision_ = decideSafetyAction(config_.watchdog, health);
  if (static_cast<int>(decision_.action) > static_cast<int>(worst_action_)) {
    worst_action_ = decision_.action;  // SafetyAction is ordered by severity
    worst_reason_ = decision_.reason;
  }
  if (health.tf_available && !lost_lidar_guard_) {
    // Which motion a lost LiDAR leaves unseen follows from the mounts as tf reports them.
    lost_lidar_guard_ = std::make_unique<LostLidarGuard>(std::array<Eigen::Vector2d, kLidarCount>{
        Eigen::Vector2d(mounts[0].x, mounts[0].y), Eigen::Vector2d(mounts[1].x, mounts[1].y)});
  }
  if (!health.tf_available && !tf_error.empty()) decision_.reason += ": " + tf_error;

  if (decision_.action == SafetyAction::kStop) return Input::Zero();
  if (decision_.action == SafetyAction::kBrake) {
    const Input braked = brake();
    if (cbmpc_) cbmpc_->recordAppliedCommand(braked);
    marker_pub_.publish(markers_.build({nullptr, nullptr, wrench, braked, decision_},
                                       ros::Time::now()));
    return braked;
  }

  fusion_->clear();
  for (int l = 0; l < kLidarCount; ++l) {
    if (decision_.action == SafetyAction::kDegrade && l == decision_.lost_lidar) continue;
    // Checked above with the same mount: a scan that reaches here is accepted.
    fusion_->addScan(toScan(*last_scan_[l]), mounts[l]);
  }
  const PointList& obstacles = fusion_->obstacles();

  Input velocity = command_;
  if (last_odom_ && messageAge(odom_received_, &last_odom_->header) <= kOdometryTimeout) {
    const auto& t = last_odom_->twist.twist;
    const Input measured(t.linear.x, t.linear.y, t.angular.z);
    if (measured.allFinite()) velocity = measured;
  }

  Input command;
  const StepResult* result = nullptr;
  if (config_.controller == "cbmpc") {
    StepInput input;
    input.wrench = wrench;
    input.velocity = velocity;
    input.obstacles = obstacles;
    result = &cbmpc_->step(input);
    command = result->command;
    solve_times_ms_.push_back(1e3 * result->solve_time_s);
    if (solve_times_ms_.size() > kSolveTimeWindow) solve_times_ms_.pop_front();
    last_slack_ = result->max_slack;
    std_msgs::Float64 slack;
    slack.data = result->max_slack;
    slack_pub_.publish(slack);
    last_clearance_ = result->min_clearance;
    if (result->outcome == StepOutcome::kFallback) {
      ++fallbacks_;
      last_fallback_ = std::string(toString(result->reason)) + ": " + result->message;
      ROS_WARN_STREAM_THROTTLE(1.0, "CB-MPC braking fallback: " << last_fallback_);
    }
  } else {
    command = baseline_->step(velocity, wrench, obstacles, config_.cbmpc.ocp.step_s);
  }

  {
    // Per-period trace; enable with the logger level (rosconsole) of ros.iwander_cbmpc.trace.
    ROS_DEBUG_NAMED("trace", "action %s obstacles %zu clear %.4f cmd %.4f %.4f %.4f solve %.1f ms ages %.3f %.3f",
             toString(decision_.action), obstacles.size(), result ? result->min_clearance : -1.0,
             command.x(), command.y(), command.z(), result ? 1e3 * result->solve_time_s : 0.0,
             health.scan_age_s[0], health.scan_age_s[1]);
  }
  if (decision_.action == SafetyAction::kDegrade && lost_lidar_guard_) {
    const Input limited = lost_lidar_guard_->limit(command, brake(), decision_.lost_lidar);
    if (limited != command && cbmpc_) cbmpc_->replaceLastCommand(limited);
    command = limited;
  }

  if (marker_pub_.getNumSubscribers() > 0) {
    marker_pub_.publish(markers_.build({result, &obstacles, wrench, command, decision_},
                                       ros::Time::now()));
  }
  if (cloud_pub_.getNumSubscribers() > 0) {
    sensor_msgs::PointCloud2 cloud;
    cloud.header.frame_id = config_.base_frame;
    cloud.header.stamp = ros::Time::now();
    sensor_msgs::PointCloud2Modifier modifier(cloud);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    modifier.resize(fusion_->fused().size());
    sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
    for (const Point2& p : fusion_->fused()) {
      *x = static_cast<float>(p.x());
      *y = static_cast<float>(p.y());
      *z = 0.0f;
      ++x;
      ++y;
      ++z;
    }
    cloud_pub_.publish(cloud);
  }
  return command;
}

void ControllerNode::onControlTick() {
  Input command = controlStep(ros::SteadyTime::now());
  if (!command.allFinite()) {
    // Never a non-finite number to the motors: count it and brake.
    ++non_finite_commands_;
    command = brake();
    if (!command.allFinite()) command = Input::Zero();
  }
  publishCommand(command);
  if (wrench_received_) {
    // How old the user's push is when the command that answers it leaves: one period at most
    // plus the step's own time.
    wrench_latency_ms_.push_back(1e3 * (ros::SteadyTime::now() - *wrench_received_).toSec());
    if (wrench_latency_ms_.size() > kSolveTimeWindow) wrench_latency_ms_.pop_front();
  }
  // diagnostic_updater schedules on ROS time: after the clock jumps back it would stay silent
  // for the whole jump. Report at once instead, which also restarts its schedule.
  const ros::Time ros_now = ros::Time::now();
  if (ros_now < last_ros_time_) {
    ROS_WARN_STREAM("ROS time jumped back by " << (last_ros_time_ - ros_now).toSec() << " s");
    diagnostics_.force_update();
  } else {
    diagnostics_.update();
  }
  last_ros_time_ = ros_now;
}

void ControllerNode::publishCommand(const Input& command) {
  geometry_msgs::Twist twist;
  twist.linear.x = command.x();
  twist.linear.y = command.y();
  twist.angular.z = command.z();
  cmd_pub_.publish(twist);
  command2_ = command_;
  command_ = command;
}

void ControllerNode::produceDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& status) {
  using diagnostic_msgs::DiagnosticStatus;
  switch (decision_.action) {
    case SafetyAction::kNormal: status.summary(DiagnosticStatus::OK, "normal"); break;
    case SafetyAction::kDegrade: status.summary(DiagnosticStatus::WARN, decision_.reason); break;
    case SafetyAction::kBrake: status.summary(DiagnosticStatus::ERROR, "braking: " + decision_.reason); break;
    case SafetyAction::kStop: status.summary(DiagnosticStatus::ERROR, decision_.reason); break;
  }
  const ros::SteadyTime now = ros::SteadyTime::now();
  status.add("safety action", toString(decision_.action));
  // A fault shorter than the reporting period (a 50 ms wrench spike) must still show up.
  status.add("worst action since last report", toString(worst_action_));
  status.add("worst action reason", worst_reason_);
  worst_action_ = decision_.action;
  worst_reason_ = decision_.reason;
  status.add("controller", config_.controller);
  status.add("armed", armed_);
  for (int l = 0; l < kLidarCount; ++l) {
    status.add(config_.lidar_frames[l] + " scan rate [Hz]", scan_rate_[l].rate(now));
    status.add(config_.lidar_frames[l] + " scan age [s]", ageOf(scan_received_[l], now));
    status.add(config_.lidar_frames[l] + " scans rejected", scans_rejected_[l]);
    status.add(config_.lidar_frames[l] + " valid beams [%]", 100.0 * scan_valid_fraction_[l]);
    status.add(config_.lidar_frames[l] + " last rejection",
               scan_rejection_[l].empty() ? std::string("none") : scan_rejection_[l]);
  }
  status.add("wrench rate [Hz]", wrench_rate_.rate(now));
  status.add("wrench age [s]", ageOf(wrench_received_, now));
  status.add("odometry rate [Hz]", odom_rate_.rate(now));
  status.add("solve time p50 [ms]", percentile(solve_times_ms_, 0.5));
  status.add("solve time p99 [ms]", percentile(solve_times_ms_, 0.99));
  status.add("wrench-to-command latency p50 [ms]", percentile(wrench_latency_ms_, 0.5));
  status.add("wrench-to-command latency p99 [ms]", percentile(wrench_latency_ms_, 0.99));
  status.add("slack in use", last_slack_);
  status.add("min clearance [m]", last_clearance_);
  status.add("fallbacks", fallbacks_);
  status.add("last fallback", last_fallback_);
  status.add("non-finite commands replaced", non_finite_commands_);
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
