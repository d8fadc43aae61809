// libFuzzer harness (issue 6): random bytes through roscpp's deserialisation of the controller
// node's inputs (two sensor_msgs/LaserScan, one geometry_msgs/WrenchStamped), then through one
// to three control periods of the node's pipeline (src/ros/controller_node.cpp controlStep),
// with the node's own conversions (src/ros/conversions.cpp, linked here) and the ROS-free core:
//   toScan(), validBeamFraction()   message -> perception::LaserScan, blind-LiDAR fraction
//   toMount(), wrenchInBase()       the tf transforms robot.launch publishes (mounts, FT sensor)
//   ScanFusion::check()             a scan the fusion rejects leaves its LiDAR blind
//   decideSafetyAction()            the watchdog: normal, degrade, brake (ages from the input)
//   brakingCommand()                when it brakes
//   ScanFusion::addScan(), obstacles()
//   CbmpcController::step()         the CB-MPC (velocity: odometry if finite, else last command)
//   VariableAdmittance::step()      the AC baseline on the same points and wrench
//   LostLidarGuard::limit()         when it degrades (one LiDAR lost)
// Not here: roscpp's transport, tf2's buffer, the timers, the publishers (no master).
// Settings: the node's defaults (node_config.h, applyDerivedSettings) with a small solve budget
// so that a million inputs fit in a campaign; the checks below do not depend on the budget.
//
// Aborts (a libFuzzer crash) if any command is non-finite or beyond the configured input limits
// (CB-MPC: by more than solver.feasibility_tolerance, the tolerance of its exact re-check; AC and
// braking: at all), if braking adds speed, if the degraded command moves toward the lost LiDAR,
// or if a step result contradicts itself.
//
// Input layout (missing bytes read as zero):
//   u8 flags     bit 0: the legs self-hit box of sim.launch
//                bit 1: odometry twist from the tail (else the last command, as without odometry)
//                bit 2: the FT sensor's transform is missing (tf lost)
//                bit 3: the FT sensor mounted turned (yaw 90 deg, upside down) instead of
//                       robot.launch's identity rotation
//                bit 4: the inputs go silent after the first period (their ages grow by T)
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
#include "iwander_cbmpc/core/braking.h"
#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/variable_admittance.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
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

// Degraded: no planar motion toward the lost LiDAR's corner beyond the braking profile, and the
// yaw rate is the braking profile's.
void checkDegraded(const char* who, const LostLidarGuard& guard, int lost, const Input& command,
                   const Input& limited, const Input& braked) {
  FUZZ_CHECK(limited.z() == braked.z(), "%s degraded yaw rate %g, braking %g", who, limited.z(),
             braked.z());
  const bool kept = limited.head<2>() == command.head<2>();
  const bool was_braked = limited.head<2>() == braked.head<2>();
  FUZZ_CHECK(was_braked || (kept && !guard.movesToward(lost, command.head<2>())),
             "%s degraded command %g %g moves toward LiDAR %d", who, limited.x(), limited.y(),
             lost);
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

// One controller's last two published commands (the node's command_, command2_).
struct History {
  Input u1 = Input::Zero();
  Input u2 = Input::Zero();
  void push(const Input& u) {
    u2 = u1;
    u1 = u;
  }
};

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
  std::array<bool, kLidarCount> have_scan{};
  for (int l = 0; l < kLidarCount; ++l) {
    have_scan[l] = scan_age_ms[l] != 255 && laserScanArraysFit(scan_bytes[l]) &&
                   deserialize(scan_bytes[l], scans[l]);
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

  CbmpcController cbmpc(node.cbmpc);
  const VariableAdmittance baseline(node.admittance_baseline, node.cbmpc.footprint,
                                    node.cbmpc.ocp.input_limit);
  perception::ScanFusion fusion(node.fusion);
  const LostLidarGuard guard(std::array<Eigen::Vector2d, kLidarCount>{
      Eigen::Vector2d(c.mounts[0].x, c.mounts[0].y), Eigen::Vector2d(c.mounts[1].x, c.mounts[1].y)});

  History cb, ac;
  for (int period = 0; period < periods; ++period) {
    const double silence = (flags & 16) ? period * step_s : 0.0;
    InputHealth health;
    health.armed = true;
    for (int l = 0; l < kLidarCount; ++l) {
      health.scan_age_s[l] = have_scan[l] ? scan_age_ms[l] * 1e-3 + silence : HUGE_VAL;
      health.scan_valid_fraction[l] = have_scan[l] ? ros_node::validBeamFraction(scans[l]) : 1.0;
    }
    health.wrench_age_s = have_wrench ? wrench_age_2ms * 2e-3 + silence : HUGE_VAL;
    health.tf_available = true;  // the LiDAR mounts are static
    Wrench wrench = Wrench::Zero();
    if (have_wrench) {
      const std::string& frame = wrench_msg.header.frame_id;
      if (frame.empty() || frame == node.base_frame) {
        wrench = ros_node::wrenchInBase(wrench_msg.wrench, nullptr);
      } else if (frame == "ft_sensor" && !(flags & 4)) {
        wrench = ros_node::wrenchInBase(wrench_msg.wrench,
                                        (flags & 8) ? &c.ft_mount_turned : &c.ft_mount);
      } else {
        health.tf_available = false;  // lookupTransform throws
      }
    }
    for (int l = 0; health.tf_available && l < kLidarCount; ++l) {
      if (have_scan[l] &&
          fusion.check(ros_node::toScan(scans[l]), c.mounts[l]) != perception::ScanError::kOk) {
        health.scan_valid_fraction[l] = 0.0;
      }
    }
    health.wrench_force_n = std::hypot(wrench.x(), wrench.y());
    health.wrench_torque_nm = std::abs(wrench.z());
    health.max_stamp_lead_s = -HUGE_VAL;
    for (int l = 0; l < kLidarCount; ++l) {
      if (have_scan[l]) {
        health.max_stamp_lead_s =
            std::max(health.max_stamp_lead_s, scans[l].header.stamp.toSec() - ros_now);
      }
    }
    if (have_wrench) {
      health.max_stamp_lead_s =
          std::max(health.max_stamp_lead_s, wrench_msg.header.stamp.toSec() - ros_now);
    }
    const SafetyDecision decision = decideSafetyAction(node.watchdog, health);
    FUZZ_CHECK(decision.action != SafetyAction::kStop, "armed node stopped: %s",
               decision.reason.c_str());
    const bool degraded = decision.action == SafetyAction::kDegrade;
    FUZZ_CHECK(degraded == (decision.lost_lidar >= 0 && decision.lost_lidar < kLidarCount),
               "lost LiDAR %d in action %s", decision.lost_lidar, toString(decision.action));
    if (verbose()) {
      std::fprintf(stderr, "period %d: %s (%s), scans %d %d, wrench %d\n", period,
                   toString(decision.action), decision.reason.c_str(), have_scan[0], have_scan[1],
                   have_wrench);
    }

    const Input cb_braked = brakingCommand(node.cbmpc.braking, cb.u1, cb.u2, step_s);
    const Input ac_braked = brakingCommand(node.cbmpc.braking, ac.u1, ac.u2, step_s);
    checkBraking("CB-MPC", cb_braked, cb.u1);
    checkBraking("AC", ac_braked, ac.u1);
    if (decision.action == SafetyAction::kBrake) {
      cbmpc.recordAppliedCommand(cb_braked);
      checkCommand("CB-MPC braked", cb_braked, node.cbmpc, node.cbmpc.solver.feasibility_tolerance);
      checkCommand("AC braked", ac_braked, node.cbmpc, 0.0);
      cb.push(cb_braked);
      ac.push(ac_braked);
      continue;
    }

    fusion.clear();
    for (int l = 0; l < kLidarCount; ++l) {
      if (degraded && l == decision.lost_lidar) continue;
      const perception::ScanError error = fusion.addScan(ros_node::toScan(scans[l]), c.mounts[l]);
      FUZZ_CHECK(error == perception::ScanError::kOk, "scan %d of a LiDAR in use rejected: %s", l,
                 perception::toString(error));
    }
    const PointList& obstacles = fusion.obstacles();
    FUZZ_CHECK(static_cast<int>(obstacles.size()) <= node.fusion.max_points, "%zu points",
               obstacles.size());
    for (const Point2& p : obstacles) {
      FUZZ_CHECK(p.allFinite(), "fused point not finite: %g %g", p.x(), p.y());
      // Every fused point lies within max_range of a mount (too-close points: nearer).
      FUZZ_CHECK(p.norm() <= node.fusion.max_range + node.fusion.max_mount_offset + 1e-9,
                 "fused point %g %g beyond the range", p.x(), p.y());
    }

    const bool odom = (flags & 2) != 0 && odom_twist.allFinite();
    // CB-MPC
    {
      StepInput input;
      input.wrench = wrench;
      input.velocity = odom ? odom_twist : cb.u1;
      input.obstacles = obstacles;
      const StepResult& r = cbmpc.step(input);
      if (verbose()) {
        std::fprintf(stderr,
                     "  %zu points, wrench %g %g %g, CB-MPC %s (%s) %s, command %g %g %g, "
                     "%.2f ms\n",
                     obstacles.size(), wrench.x(), wrench.y(), wrench.z(), toString(r.outcome),
                     toString(r.reason), r.message.c_str(), r.command.x(), r.command.y(),
                     r.command.z(), 1e3 * r.solve_time_s);
      }
      checkResult(r, node.cbmpc);
      Input command = r.command;
      if (degraded) {
        const Input limited = guard.limit(command, cb_braked, decision.lost_lidar);
        checkDegraded("CB-MPC", guard, decision.lost_lidar, command, limited, cb_braked);
        if (limited != command) cbmpc.replaceLastCommand(limited);
        command = limited;
      }
      checkCommand("CB-MPC published", command, node.cbmpc, node.cbmpc.solver.feasibility_tolerance);
      cb.push(command);
    }
    // AC baseline
    {
      Input command = baseline.step(odom ? odom_twist : ac.u1, wrench, obstacles, step_s);
      checkCommand("AC", command, node.cbmpc, 0.0);
      if (degraded) {
        const Input limited = guard.limit(command, ac_braked, decision.lost_lidar);
        checkDegraded("AC", guard, decision.lost_lidar, command, limited, ac_braked);
        command = limited;
      }
      checkCommand("AC published", command, node.cbmpc, 0.0);
      ac.push(command);
    }
  }
  return 0;
}
