// libFuzzer harness: random bytes through roscpp's deserialisation of the controller node's
// inputs (two sensor_msgs/LaserScan, one geometry_msgs/WrenchStamped), then through one to three
// control periods of the node's pipeline: the node's own conversions (src/ros/conversions.cpp,
// linked here) and the supervisor the node runs (supervisor/control_period_supervisor.h), once
// with the CB-MPC and once with the AC baseline:
//   toScan(), frameMismatch()       message -> perception::LaserScan; the frame check (flag 6)
//   toMount(), wrenchInBase()       the tf transforms robot.launch publishes (mounts, FT sensor)
//   ControlPeriodSupervisor::runPeriod()  checks, watchdog, fusion, controller, deadline and
//                                   backup (flag 5: seeded solve latency), LostLidarGuard
// Not here: roscpp's transport, tf2's buffer, the timers, the publishers (no master).
// Settings: the node's defaults (node_config.h, applyDerivedSettings) with a small solve budget
// so that a million inputs fit in a campaign; the checks below do not depend on the budget.
//
// Aborts (a libFuzzer crash) if any command is non-finite or beyond the configured input limits,
// if the supervisor had to clamp one, if braking adds speed, if the degraded command moves toward
// the lost LiDAR or turns faster than a brake would, or if a step result contradicts itself.
//
// Input layout (missing bytes read as zero):
//   u8 flags     bit 0: the legs self-hit box of sim.launch
//                bit 1: odometry twist from the tail (else the last command, as without odometry)
//                bit 2: the FT sensor's transform is missing (tf lost)
//                bit 3: the FT sensor mounted turned (yaw 90 deg, upside down) instead of
//                       robot.launch's identity rotation
//                bit 4: the inputs go silent after the first period (their ages grow by T)
//                bit 5: half of the CB-MPC's solves get an injected latency (deadline misses)
//                bit 6: the scans' frame ids are checked against the mounts' (else taken as
//                       matching: random frame ids would reject nearly every scan)
//   u8 periods   1 + b % 3 control periods, each with the same messages
//   u8 x 2       age of each scan [ms] (255: never received)
//   u8           age of the wrench [2 ms] (255: never received)
//   u8           the node's ROS clock minus the newest stamp: (b - 128) [ms]
//   3 x (u32 little-endian length, that many bytes): serialized LaserScan (front-right),
//                LaserScan (rear-left), WrenchStamped
//   tail: 3 doubles (vx, vy, wz) of the odometry twist (flag bit 1)
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/serialization.h>
#include <sensor_msgs/LaserScan.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#define IWANDER_FUZZ_HARNESS "fuzz_ros_inputs"
#include "fuzz_check.h"
#include "conversions.h"
#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"
#include "node_config.h"

namespace {

using namespace iwander_cbmpc;

using fuzz::verbose;

// Solve budget of the harness [s] (the node: 0.05 s). Under ASan + UBSan a full solve with 20
// points takes 4-13 ms; with this budget most such steps run out of time and keep the last
// exactly feasible plan or brake, which the checks cover like any other outcome, while steps
// with few points still converge. On one core, 2 ms: 570 exec/s over the first 25 s (397 exec/s
// averaged over 10^6 inputs); 1 ms: 720 exec/s, but 15 % less coverage after 25 s.
constexpr double kFuzzSolveBudget = 0.002;

using Bytes = std::pair<const std::uint8_t*, std::size_t>;

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  double f64() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(u8()) << (8 * i);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  // The next `length` bytes (fewer at the end of the input).
  Bytes bytes(std::uint32_t length) {
    const std::size_t n = std::min<std::size_t>(length, size_ - pos_);
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return {p, n};
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// roscpp's VectorSerializer::read (ros/serialization.h) resizes the vector to its declared
// length BEFORE it checks the stream, and computes the byte count in 32 bits: a 40-byte
// LaserScan can ask for a 16 GiB vector, or (length >= 2^30) wrap around and get a vector of
// 2^30 zero ranges out of 4 bytes. roscpp's transport bounds a whole message to 1 GB, not the
// arrays inside it. That is ROS's code, not ours, and under libFuzzer it only ever reports the
// malloc limit; so a buffer whose float arrays declare more bytes than it holds is skipped.
bool laserScanArraysFit(const Bytes& buffer) {
  const std::uint8_t* data = buffer.first;
  const std::size_t size = buffer.second;
  std::size_t pos = 0;
  auto u32 = [&](std::uint32_t& v) {
    if (size - pos < 4) return false;
    std::memcpy(&v, data + pos, 4);
    pos += 4;
    return true;
  };
  std::uint32_t v = 0;
  // Header: seq, stamp.sec, stamp.nsec, frame_id (length + bytes).
  if (!u32(v) || !u32(v) || !u32(v) || !u32(v)) return true;  // roscpp throws StreamOverrun
  if (v > size - pos) return true;                             // likewise (strings check first)
  pos += v;
  if (size - pos < 7 * 4) return true;  // the seven float32 fields
  pos += 7 * 4;
  for (int array = 0; array < 2; ++array) {  // ranges, intensities
    if (!u32(v)) return true;
    const std::uint64_t bytes = 4ull * v;
    if (bytes > size - pos) return false;
    pos += static_cast<std::size_t>(bytes);
  }
  return true;
}

template <class Message>
bool deserialize(const Bytes& buffer, Message& message) {
  // IStream takes a non-const pointer but only reads.
  ros::serialization::IStream stream(const_cast<std::uint8_t*>(buffer.first),
                                     static_cast<std::uint32_t>(buffer.second));
  try {
    ros::serialization::deserialize(stream, message);
  } catch (const ros::serialization::StreamOverrunException&) {
    return false;  // roscpp drops the message; the node never sees it
  }
  return true;
}

// A static_transform_publisher's "x y z yaw pitch roll" as tf2 hands it to the node.
geometry_msgs::Transform transform(double x, double y, double z, double yaw, double roll) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  geometry_msgs::Transform t;
  t.translation.x = x;
  t.translation.y = y;
  t.translation.z = z;
  t.rotation.w = q.w();
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  return t;
}

struct Config {
  ros_node::NodeConfig node;
  std::array<perception::MountPose, kLidarCount> mounts;  // robot.launch, through toMount()
  geometry_msgs::Transform ft_mount;                      // robot.launch
  geometry_msgs::Transform ft_mount_turned;
};

const Config& config(bool legs_box) {
  static const auto make = [](bool legs) {
    Config c;
    ros_node::applyDerivedSettings(c.node);
    c.node.cbmpc.solver.max_solve_time_s = kFuzzSolveBudget;
    if (legs) {
      // sim.launch: cbmpc_controller/fusion/self_hit_box [-0.41, -0.23, -0.25, 0.23], all heights.
      perception::SelfHitBox box;
      box.min = Eigen::Vector3d(-0.41, -0.23, -std::numeric_limits<double>::infinity());
      box.max = Eigen::Vector3d(-0.25, 0.23, std::numeric_limits<double>::infinity());
      c.node.fusion.self_hit_boxes.assign(1, box);
    }
    c.mounts[0] = ros_node::toMount(transform(0.45, -0.40, 0.30, -1.5707963, 0.0));
    c.mounts[1] = ros_node::toMount(transform(-0.45, 0.40, 0.30, 1.5707963, 0.0));
    c.ft_mount = transform(0.0, 0.0, 1.0, 0.0, 0.0);
    c.ft_mount_turned = transform(0.05, -0.02, 1.0, 1.5707963, 3.14159265);
    return c;
  };
  static const Config plain = make(false);
  static const Config legs = make(true);
  return legs_box ? legs : plain;
}

void checkCommand(const char* who, const Input& u, const CbmpcSettings& s, double tolerance) {
  FUZZ_CHECK(u.allFinite(), "%s command not finite: %g %g %g", who, u.x(), u.y(), u.z());
  for (int d = 0; d < 3; ++d) {
    FUZZ_CHECK(std::abs(u[d]) - s.ocp.input_limit[d] <= tolerance,
               "%s command[%d] = %.17g beyond the input limit %g", who, d, u[d],
               s.ocp.input_limit[d]);
  }
}

// Braking never adds speed (core/braking.h).
void checkBraking(const char* who, const Input& braked, const Input& previous) {
  FUZZ_CHECK(braked.allFinite(), "%s braking not finite", who);
  for (int d = 0; d < 3; ++d) {
    FUZZ_CHECK(std::abs(braked[d]) <= std::abs(previous[d]),
               "%s braking added speed on channel %d: %.17g after %.17g", who, d, braked[d],
               previous[d]);
  }
}

void checkResult(const StepResult& r, const CbmpcSettings& s) {
  checkCommand("CB-MPC", r.command, s, s.solver.feasibility_tolerance);
  const auto n = static_cast<std::size_t>(s.ocp.horizon_steps);
  FUZZ_CHECK(r.plan.size() == n, "plan has %zu inputs, N = %zu", r.plan.size(), n);
  FUZZ_CHECK(r.predicted.size() == n + 1, "prediction has %zu states", r.predicted.size());
  FUZZ_CHECK(r.slack.size() == n, "slack has %zu entries", r.slack.size());
  FUZZ_CHECK(r.plan[0] == r.command, "command is not the plan's first input");
  if (r.outcome != StepOutcome::kFallback) {
    FUZZ_CHECK(r.reason == FallbackReason::kNone, "solved with a fallback reason");
    FUZZ_CHECK(r.max_violation <= s.solver.feasibility_tolerance, "accepted plan violates by %g",
               r.max_violation);
    for (const Input& u : r.plan) checkCommand("CB-MPC plan", u, s, s.solver.feasibility_tolerance);
  } else {
    FUZZ_CHECK(r.reason != FallbackReason::kNone, "fallback without a reason");
  }
  FUZZ_CHECK(static_cast<std::size_t>(r.point_count) * n == r.active_faces.size(),
             "active faces %zu for %d points", r.active_faces.size(), r.point_count);
  for (int face : r.active_faces) FUZZ_CHECK(face >= 0 && face < 4, "active face %d", face);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in(data, size);
  const std::uint8_t flags = in.u8();
  const int periods = 1 + in.u8() % 3;
  const std::array<std::uint8_t, kLidarCount> scan_age_ms{in.u8(), in.u8()};
  const std::uint8_t wrench_age_2ms = in.u8();
  const double clock_minus_newest_stamp = (static_cast<int>(in.u8()) - 128) * 1e-3;
  const std::array<Bytes, kLidarCount> scan_bytes{in.bytes(in.u32()), in.bytes(in.u32())};
  const Bytes wrench_bytes = in.bytes(in.u32());
  const Input odom_twist(in.f64(), in.f64(), in.f64());

  const Config& c = config((flags & 1) != 0);
  const ros_node::NodeConfig& node = c.node;
  const double step_s = node.cbmpc.ocp.step_s;

  // Deserialisation as roscpp's subscription does it; an undecodable message never arrives.
  std::array<sensor_msgs::LaserScan, kLidarCount> scans;
  std::array<perception::LaserScan, kLidarCount> core_scans;
  std::array<bool, kLidarCount> have_scan{};
  for (int l = 0; l < kLidarCount; ++l) {
    have_scan[l] = scan_age_ms[l] != 255 && laserScanArraysFit(scan_bytes[l]) &&
                   deserialize(scan_bytes[l], scans[l]);
    if (have_scan[l]) core_scans[l] = ros_node::toScan(scans[l]);
  }
  geometry_msgs::WrenchStamped wrench_msg;
  const bool have_wrench = wrench_age_2ms != 255 && deserialize(wrench_bytes, wrench_msg);

  // The node's ROS clock, from the newest stamp of what arrived.
  double newest_stamp = 0.0;
  for (int l = 0; l < kLidarCount; ++l) {
    if (have_scan[l]) newest_stamp = std::max(newest_stamp, scans[l].header.stamp.toSec());
  }
  if (have_wrench) newest_stamp = std::max(newest_stamp, wrench_msg.header.stamp.toSec());
  const double ros_now = newest_stamp + clock_minus_newest_stamp;

  // Both controllers, each behind its own supervisor, as the node builds them.
  std::array<supervisor::ControlPeriodSupervisor*, 2> supervisors{};
  std::array<std::unique_ptr<supervisor::ControlPeriodSupervisor>, 2> owned;
  for (int k = 0; k < 2; ++k) {
    ros_node::NodeConfig as_node = node;
    as_node.controller = k == 0 ? "cbmpc" : "admittance";
    // Simulated timing: a crash input reproduces whatever the machine's speed.
    supervisor::SupervisorConfig period =
        ros_node::supervisorConfigOf(as_node, supervisor::TimingMode::kSimulated);
    if (flags & 32) {
      period.latency_injection.probability = 0.5;
      period.latency_injection.seed = flags;
    }
    owned[k] = std::make_unique<supervisor::ControlPeriodSupervisor>(period);
    supervisors[k] = owned[k].get();
  }
  const LostLidarGuard guard(std::array<Eigen::Vector2d, kLidarCount>{
      Eigen::Vector2d(c.mounts[0].x, c.mounts[0].y), Eigen::Vector2d(c.mounts[1].x, c.mounts[1].y)});

  for (int period = 0; period < periods; ++period) {
    const double silence = (flags & 16) ? period * step_s : 0.0;
    supervisor::PeriodInput input;
    input.armed = true;
    input.tf_available = true;  // the LiDAR mounts are static
    for (int l = 0; l < kLidarCount; ++l) {
      supervisor::LidarInput& lidar = input.lidars[l];
      lidar.mount = c.mounts[l];
      lidar.age_s = have_scan[l] ? scan_age_ms[l] * 1e-3 + silence : HUGE_VAL;
      if (!have_scan[l]) continue;
      lidar.scan = &core_scans[l];
      lidar.sequence = 1;
      if (flags & 64) {
        lidar.rejection = ros_node::frameMismatch(scans[l].header.frame_id, node.lidar_frames[l]);
      }
      input.max_stamp_lead_s =
          std::max(input.max_stamp_lead_s, scans[l].header.stamp.toSec() - ros_now);
    }
    input.wrench_age_s = have_wrench ? wrench_age_2ms * 2e-3 + silence : HUGE_VAL;
    if (have_wrench) {
      const std::string& frame = wrench_msg.header.frame_id;
      if (frame.empty() || frame == node.base_frame) {
        input.wrench = ros_node::wrenchInBase(wrench_msg.wrench, nullptr);
      } else if (frame == "ft_sensor" && !(flags & 4)) {
        input.wrench = ros_node::wrenchInBase(wrench_msg.wrench,
                                              (flags & 8) ? &c.ft_mount_turned : &c.ft_mount);
      } else {
        input.tf_available = false;  // lookupTransform throws
        input.tf_error = "no transform for " + frame;
      }
      input.max_stamp_lead_s =
          std::max(input.max_stamp_lead_s, wrench_msg.header.stamp.toSec() - ros_now);
    }
    if ((flags & 2) != 0) input.measured_velocity = odom_twist;

    for (int k = 0; k < 2; ++k) {
      const char* who = k == 0 ? "CB-MPC" : "AC";
      supervisor::ControlPeriodSupervisor& sup = *supervisors[k];
      const Input previous = sup.lastCommand();
      const supervisor::PeriodResult& r = sup.runPeriod(input);
      const SafetyDecision& decision = r.decision;
      FUZZ_CHECK(decision.action != SafetyAction::kStop, "armed node stopped: %s",
                 decision.reason.c_str());
      const bool degraded = decision.action == SafetyAction::kDegrade;
      FUZZ_CHECK(degraded == (decision.lost_lidar >= 0 && decision.lost_lidar < kLidarCount),
                 "lost LiDAR %d in action %s", decision.lost_lidar, toString(decision.action));
      if (verbose()) {
        std::fprintf(stderr, "period %d %s: %s (%s), %s, backup %s, command %g %g %g\n", period,
                     who, toString(decision.action), decision.reason.c_str(),
                     supervisor::toString(r.outcome), supervisor::toString(r.backup),
                     r.command.x(), r.command.y(), r.command.z());
      }
      // The supervisor clamps: exactly within the limits, whatever produced the command.
      checkCommand(who, r.command, node.cbmpc, 0.0);
      FUZZ_CHECK(sup.counters().commands_clamped == 0, "%s: a command beyond the limits was made",
                 who);
      const bool braking = decision.action == SafetyAction::kBrake ||
                           r.backup == supervisor::Backup::kObstacleAwareBrake;
      if (braking) checkBraking(who, r.command, previous);
      if (degraded && guard.movesToward(decision.lost_lidar, r.command.head<2>())) {
        // Motion toward the lost LiDAR's corner only as a brake does it.
        checkBraking(who, r.command, previous);
      }
      if (degraded) {
        FUZZ_CHECK(std::abs(r.command.z()) <= std::abs(previous.z()),
                   "%s degraded yaw rate %g after %g", who, r.command.z(), previous.z());
      }
      if (r.obstacles != nullptr) {
        FUZZ_CHECK(static_cast<int>(r.obstacles->size()) <= node.fusion.max_points, "%zu points",
                   r.obstacles->size());
        for (const Point2& p : *r.obstacles) {
          FUZZ_CHECK(p.allFinite(), "point not finite: %g %g", p.x(), p.y());
        }
      }
      if (k == 0 && r.step != nullptr) checkResult(*r.step, node.cbmpc);
    }
  }
  return 0;
}
