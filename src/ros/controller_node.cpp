#include "controller_node.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "conversions.h"
#include "parameter_loader.h"
#include "iwander_cbmpc/core/percentile.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

constexpr std::size_t kSolveTimeWindow = 600;  // one minute at 10 Hz, for p50 / p99
constexpr double kOdometryTimeout = 0.2;        // older odometry: use the last command [s]

// A rolling window's percentile (core/percentile.h, as the protocol and the benchmarks).
double windowPercentile(const std::deque<double>& window, double q) {
  return percentile({window.begin(), window.end()}, q);
}

double ageOf(const std::optional<ros::SteadyTime>& received, const ros::SteadyTime& now) {
  return received ? (now - *received).toSec() : std::numeric_limits<double>::infinity();
}

}  // namespace

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh),
      private_nh_(private_nh),
      markers_(CbmpcSettings(), "base_link", 0.5),
      tf_listener_(tf_buffer_) {
  LoadResult loaded = loadNodeConfig(private_nh_);
  config_ = loaded.config;
  ROS_INFO_STREAM("iwander_cbmpc controller: effective configuration");
  for (const std::string& line : loaded.effective) ROS_INFO_STREAM("  " << line);
  if (loaded.errors.empty()) {
    try {
      // Under /use_sim_time the world waits for this node (the simulator's lockstep): the
      // machine's own speed must not decide a simulated run, so only injected latency counts.
      const supervisor::SupervisorConfig period = supervisorConfigOf(
          config_, ros::Time::isSimTime() ? supervisor::TimingMode::kSimulated
                                          : supervisor::TimingMode::kSteady);
      supervisor_ = std::make_unique<supervisor::ControlPeriodSupervisor>(period);
      armed_ = true;
      if (config_.solve_latency.enabled()) {
        ROS_WARN_STREAM("TEST HOOK: " << 100.0 * config_.solve_latency.probability
                                      << " % of solves are delayed (test_hooks/solve_latency); "
                                         "never on a walker with a person in it");
      }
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
  markers_ = MarkerBuilder(config_.cbmpc, config_.base_frame, 0.5);

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("cbmpc/markers", 1);
  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("cbmpc/fused_cloud", 1);
  slack_pub_ = nh_.advertise<std_msgs::Float64>("cbmpc/max_slack", 1);
  period_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("cbmpc/period", 10);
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
  last_core_scan_[lidar] = toScan(*msg);
  ++scan_sequence_[lidar];
  scan_received_[lidar] = ros::SteadyTime::now();
  scan_publishers_[lidar].onMessage(event.getPublisherName(), scan_received_[lidar]->toSec());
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

// The FT sensor's wrench about the base origin in the base frame (conversions.h). The sensor is
// bolted on: its transform is fixed at the first lookup, and a later one that differs is a fault.
bool ControllerNode::wrenchInBase(Wrench& wrench, std::string& why, std::string& origin_fault) {
  const std::string& frame = last_wrench_->header.frame_id;
  if (frame.empty() || frame == config_.base_frame) {
    wrench = ros_node::wrenchInBase(last_wrench_->wrench, nullptr);
    return true;
  }
  geometry_msgs::Transform t;
  try {
    t = tf_buffer_.lookupTransform(config_.base_frame, frame, ros::Time(0)).transform;
  } catch (const tf2::TransformException& e) {
    why = e.what();
    return false;
  }
  if (!fixed_ft_mount_) fixed_ft_mount_ = t;
  const geometry_msgs::Transform& f = *fixed_ft_mount_;
  constexpr double kMountTolerance = 1e-3;  // [m], quaternion components
  const double moved = std::max({std::abs(t.translation.x - f.translation.x),
                                 std::abs(t.translation.y - f.translation.y),
                                 std::abs(t.translation.z - f.translation.z),
                                 // q and -q are the same rotation
                                 std::min(std::abs(t.rotation.w - f.rotation.w) +
                                              std::abs(t.rotation.x - f.rotation.x) +
                                              std::abs(t.rotation.y - f.rotation.y) +
                                              std::abs(t.rotation.z - f.rotation.z),
                                          std::abs(t.rotation.w + f.rotation.w) +
                                              std::abs(t.rotation.x + f.rotation.x) +
                                              std::abs(t.rotation.y + f.rotation.y) +
                                              std::abs(t.rotation.z + f.rotation.z))});
  if (!(moved <= kMountTolerance) && origin_fault.empty()) {
    std::ostringstream os;
    os << "mount of " << frame << " moved by " << moved << " from its first transform";
    origin_fault = os.str();
  }
  wrench = ros_node::wrenchInBase(last_wrench_->wrench, &f);
  return true;
}

Input ControllerNode::controlStep(const SteadyTime& now,
                                  SteadyClock::time_point period_start) {
  if (!supervisor_) {
    decision_ = SafetyDecision();
    decision_.reason = "not armed: " + not_armed_reason_;
    outcome_ = supervisor::PeriodOutcome::kStopped;
    return Input::Zero();
  }
  supervisor::PeriodInput in;
  in.armed = armed_;
  in.not_armed_reason = not_armed_reason_;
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
  in.input_origin_fault = publisherConflict(now);
  in.tf_available = true;
  for (int l = 0; l < kLidarCount; ++l) {
    supervisor::LidarInput& lidar = in.lidars[l];
    lidar.age_s = messageAge(scan_received_[l], last_scan_[l] ? &last_scan_[l]->header : nullptr);
    in.tf_available =
        in.tf_available && lookupMount(config_.lidar_frames[l], lidar.mount, in.tf_error);
    if (in.tf_available) holdMount(l, lidar.mount, in.input_origin_fault);
    if (!last_scan_[l]) continue;
    lidar.scan = &last_core_scan_[l];
    lidar.sequence = scan_sequence_[l];
    // A scan from another frame than its LiDAR's mount is no view of that LiDAR at all.
    lidar.rejection = frameMismatch(last_scan_[l]->header.frame_id, config_.lidar_frames[l]);
  }
  in.wrench_age_s = messageAge(wrench_received_, last_wrench_ ? &last_wrench_->header : nullptr);
  if (in.tf_available && last_wrench_) {
    in.tf_available = wrenchInBase(in.wrench, in.tf_error, in.input_origin_fault);
  }
  for (int l = 0; l < kLidarCount; ++l) {
    if (last_scan_[l]) {
      in.max_stamp_lead_s =
          std::max(in.max_stamp_lead_s, last_scan_[l]->header.stamp.toSec() - ros_now);
    }
  }
  if (last_wrench_) {
    in.max_stamp_lead_s = std::max(in.max_stamp_lead_s, last_wrench_->header.stamp.toSec() - ros_now);
  }
  // Odometry is optional, but one from the future says the clocks disagree, as any other input.
  if (last_odom_ && messageAge(odom_received_, nullptr) <= kOdometryTimeout) {
    in.max_stamp_lead_s = std::max(in.max_stamp_lead_s, last_odom_->header.stamp.toSec() - ros_now);
    if (messageAge(odom_received_, &last_odom_->header) <= kOdometryTimeout) {
      const auto& t = last_odom_->twist.twist;
      in.measured_velocity = Input(t.linear.x, t.linear.y, t.angular.z);
    }
  }

  const supervisor::PeriodResult& r = supervisor_->runPeriod(in, period_start);
  decision_ = r.decision;
  outcome_ = r.outcome;
  backup_ = r.backup;
  scan_rejection_ = r.rejection;
  scan_valid_fraction_ = r.valid_fraction;
  if (static_cast<int>(decision_.action) > static_cast<int>(worst_action_)) {
    worst_action_ = decision_.action;  // SafetyAction is ordered by severity
    worst_reason_ = decision_.reason;
  }
  report(r);
  if (r.step != nullptr) {
    solve_times_ms_.push_back(1e3 * r.solve_time_s);
    if (solve_times_ms_.size() > kSolveTimeWindow) solve_times_ms_.pop_front();
    last_slack_ = r.outcome == supervisor::PeriodOutcome::kDeadlineMissed ? 0.0 : r.step->max_slack;
    std_msgs::Float64 slack;
    slack.data = last_slack_;
    slack_pub_.publish(slack);
    last_clearance_ = r.step->min_clearance;
  }
  work_times_ms_.push_back(1e3 * r.work_time_s);
  if (work_times_ms_.size() > kSolveTimeWindow) work_times_ms_.pop_front();
  ROS_DEBUG_NAMED("trace", "action %s outcome %s backup %s obstacles %zu cmd %.4f %.4f %.4f work %.1f ms ages %.3f %.3f",
                  toString(decision_.action), toString(r.outcome), toString(r.backup),
                  r.obstacles ? r.obstacles->size() : 0, r.command.x(), r.command.y(),
                  r.command.z(), 1e3 * r.work_time_s, in.lidars[0].age_s, in.lidars[1].age_s);

  // The plan drawn is the one in force: a late or abandoned plan is not shown as the walker's.
  const bool plan_in_force = r.outcome == supervisor::PeriodOutcome::kSolved ||
                             r.outcome == supervisor::PeriodOutcome::kSolvedWithSlack;
  if (marker_pub_.getNumSubscribers() > 0) {
    marker_pub_.publish(markers_.build({plan_in_force ? r.step : nullptr, r.obstacles, in.wrench,
                                        r.command, decision_, supervisor::toString(r.outcome)},
                                       ros::Time::now()));
  }
  if (cloud_pub_.getNumSubscribers() > 0) {
    sensor_msgs::PointCloud2 cloud;
    cloud.header.frame_id = config_.base_frame;
    cloud.header.stamp = ros::Time::now();
    sensor_msgs::PointCloud2Modifier modifier(cloud);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    const PointList& fused = supervisor_->fusedCloud();
    modifier.resize(fused.size());
    sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
    for (const Point2& p : fused) {
      *x = static_cast<float>(p.x());
      *y = static_cast<float>(p.y());
      *z = 0.0f;
      ++x;
      ++y;
      ++z;
    }
    cloud_pub_.publish(cloud);
  }
  return r.command;
}

void ControllerNode::report(const supervisor::PeriodResult& r) {
  for (int l = 0; l < kLidarCount; ++l) {
    if (r.new_rejection[l]) {
      ROS_WARN_STREAM_THROTTLE(1.0, "scan of " << config_.lidar_frames[l]
                                                << " rejected: " << r.rejection[l]);
    }
  }
  if (!r.decision.reason.empty() &&
      r.decision.reason.rfind("input from an unexpected source", 0) == 0) {
    ROS_ERROR_STREAM_THROTTLE(1.0, r.decision.reason);
  }
  if (r.outcome == supervisor::PeriodOutcome::kControllerFallback) {
    last_fallback_ = r.message;
  } else if (r.outcome == supervisor::PeriodOutcome::kDeadlineMissed) {
    last_fallback_ = std::string("deadline missed: ") + r.message;
  }
  supervisor::StatusLine line;
  if (narrator_.update(r, ros::SteadyTime::now().toSec(), line)) {
    switch (line.severity) {
      case supervisor::StatusLine::Severity::kInfo: ROS_INFO_STREAM("walker: " << line.text); break;
      case supervisor::StatusLine::Severity::kWarn: ROS_WARN_STREAM("walker: " << line.text); break;
      case supervisor::StatusLine::Severity::kError:
        ROS_ERROR_STREAM("walker: " << line.text);
        break;
    }
  }
}

void ControllerNode::onControlTick() {
  const auto period_start = SteadyClock::now();
  const ros::Time period_stamp = ros::Time::now();
  Input command = controlStep(ros::SteadyTime::now(), period_start);
  if (!command.allFinite()) {
    // The supervisor never hands one out; should it, the motors still get none.
    ++non_finite_commands_;
    command = Input::Zero();
  }
  publishCommand(command);
  publishPeriod(period_stamp, command);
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
  command_ = command;
}

void ControllerNode::publishPeriod(const ros::Time& stamp, const Input& command) {
  // /diagnostics reports once a second; this says, per period and stamped, what the walker
  // was told and why, for a rosbag of a run and for tests that time the answer to a fault.
  using diagnostic_msgs::DiagnosticStatus;
  diagnostic_msgs::DiagnosticArray period;
  period.header.stamp = stamp;
  DiagnosticStatus status;
  status.name = "cbmpc_controller period";
  status.hardware_id = "iwander_cbmpc";
  switch (decision_.action) {
    case SafetyAction::kNormal: status.level = DiagnosticStatus::OK; break;
    case SafetyAction::kDegrade: status.level = DiagnosticStatus::WARN; break;
    case SafetyAction::kBrake:
    case SafetyAction::kStop: status.level = DiagnosticStatus::ERROR; break;
  }
  status.message = decision_.reason.empty() ? std::string("normal") : decision_.reason;
  const auto add = [&status](const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    status.values.push_back(kv);
  };
  add("safety action", toString(decision_.action));
  add("outcome", toString(outcome_));
  add("backup", toString(backup_));
  std::ostringstream cmd;
  cmd.precision(6);
  cmd << command.x() << " " << command.y() << " " << command.z();
  add("command vx vy wz [m/s m/s rad/s]", cmd.str());
  period.status.push_back(status);
  period_pub_.publish(period);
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
    status.add(config_.lidar_frames[l] + " scans rejected",
               supervisor_ ? supervisor_->counters().scans_rejected[l] : 0);
    status.add(config_.lidar_frames[l] + " valid beams [%]", 100.0 * scan_valid_fraction_[l]);
    status.add(config_.lidar_frames[l] + " last rejection",
               scan_rejection_[l].empty() ? std::string("none") : scan_rejection_[l]);
  }
  status.add("wrench rate [Hz]", wrench_rate_.rate(now));
  status.add("wrench age [s]", ageOf(wrench_received_, now));
  status.add("odometry rate [Hz]", odom_rate_.rate(now));
  status.add("outcome", toString(outcome_));
  status.add("backup", toString(backup_));
  status.add("solve time p50 [ms]", windowPercentile(solve_times_ms_, 0.5));
  status.add("solve time p99 [ms]", windowPercentile(solve_times_ms_, 0.99));
  status.add("wrench-to-command latency p50 [ms]", windowPercentile(wrench_latency_ms_, 0.5));
  status.add("wrench-to-command latency p99 [ms]", windowPercentile(wrench_latency_ms_, 0.99));
  status.add("slack in use", last_slack_);
  // Before the first plan there is no clearance to report, and 0 would read as contact.
  if (std::isfinite(last_clearance_)) {
    status.add("min clearance [m]", last_clearance_);
  } else {
    status.add("min clearance [m]", std::string("n/a (no plan yet)"));
  }
  status.add("period work p99 [ms]", windowPercentile(work_times_ms_, 0.99));
  status.add("deadline [ms]", 1e3 * config_.supervisor.deadline_s);
  const supervisor::SupervisorCounters none;
  const supervisor::SupervisorCounters& counters = supervisor_ ? supervisor_->counters() : none;
  status.add("fallbacks", counters.controller_fallbacks);
  status.add("deadline misses", counters.deadline_misses);
  status.add("shifted-plan periods", counters.shifted_plan_periods);
  status.add("brakes below a floor", counters.brakes_below_floor);
  status.add("stopping-guard cuts", counters.stopping_guard_periods);
  status.add("last fallback", last_fallback_);
  status.add("non-finite commands replaced", non_finite_commands_);
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
