// cbmpc_simulator_node: the ROS face of the ROS-free simulator core (sim/). It loads a world
// file, runs the omnidirectional base, both LiDARs and the simulated user at 40 Hz, and
// publishes what the robot's drivers would: both LaserScans, the FT wrench (WrenchStamped in
// the sensor frame), Odometry and TF odom -> base_link (REP 105). It subscribes to cmd_vel and,
// like a base driver, stops on a command older than 0.25 s. The static mounts come from
// robot.launch, as on the robot.
//
// Time: under /use_sim_time the node owns the clock and publishes /clock every 40 Hz tick,
// after that tick's scans, wrench and odometry, in lockstep with the controller: the
// controller's timer fires on every fourth tick (its period T = lockstep_period_s), and at
// those ticks the clock waits for the step's cmd_vel (up to lockstep_timeout_s of wall time;
// then it goes on, and the base's command timeout stops a walker whose controller died). The
// command drives the base from that tick on, as on a robot without latency, so a loaded
// machine slows the run down instead of delaying the controller's answer. Until the first
// command the clock waits after every tick, which finds the controller's phase. Runs are
// paced at most at speed_up (<= 10) times real time. lockstep_period_s 0 never waits.
// Without /use_sim_time it runs on the wall clock and speed_up must be 1.
//
// Fault injection (rostests test/ros/fault_*.test): ~fault names one fault that starts
// fault_start_s after the trial start and lasts fault_duration_s; sim/fault (latched
// DiagnosticArray, level WARN while active) says when. fault_lidar is front_right, rear_left
// or both. lidar_silent (fault_lidar stops publishing), lidars_silent (both), frozen_stamp (fault_lidar keeps publishing with the
// stamp of the fault's start), valid_beams (fault_lidar's beams are spoilt except a
// fault_valid_fraction of them, evenly spread; fault_invalid_range says with what: nan, zero,
// negative (-1 m) or beyond_max (range_max + 1 m)),
// ft_silent (no wrench), wrench_spike (the user's wrench times fault_spike_factor),
// clock_jump (the clock jumps back by fault_clock_jump_s at the fault's start).
// ~hold_start_until_subscribed (a list of this node's topics, default none) holds the trial's
// start, after the first command, until each has a subscriber: a checker that connects late
// on a loaded machine would otherwise miss the latched start of a fault.
//
// The simulator's odometry is perfect: the odom frame is the world frame of the world file.
// Extra topics for tests and tools: sim/ground_truth (Odometry), sim/collisions (Int32, latched
// count), sim/collision (PointStamped per new contact, where the base stopped), sim/clearance
// (Float64, exact footprint-to-world distance), sim/world_markers (latched MarkerArray),
// sim/map (latched nav_msgs/OccupancyGrid in odom, when the world has a map),
// sim/command_received (TwistStamped: each cmd_vel as received, stamped with the tick it
// arrived in). A checker that stamped messages on arrival would measure its own scheduling
// on a loaded machine; these stamps are exact. The stamps of sim/fault and
// sim/command_received are simulated time without injected clock jumps (the ROS clock until
// a clock_jump fault, that plus the jump after it), so they never run backwards.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Int32.h>
#include <std_msgs/String.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "iwander_cbmpc/sim/world.h"
#include "parameter_table.h"
#include "node_command_line.h"
#include "world_markers.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

constexpr double kPeriod = 0.025;         // LiDARs, base and user at 40 Hz [s]
constexpr double kCommandTimeout = 0.25;  // like a base driver: stale cmd_vel stops [s]
constexpr int kBothLidars = 2;            // ~fault_lidar both

constexpr const char* kUsage =
    "usage: cbmpc_simulator_node [--help] [ROS arguments...]\n"
    "The walker in simulation: loads a world file and runs the omnidirectional base, both\n"
    "LiDARs and the simulated user at 40 Hz; publishes the scans, the FT wrench, odometry, TF\n"
    "odom -> base_link and (under /use_sim_time) /clock, and follows cmd_vel. Topics and\n"
    "parameters: README.md, section \"Simulator\" (launch/sim.launch sets them).\n"
    "ROS remapping arguments (NAME:=VALUE, __name:=, _param:=) are accepted.\n";

sensor_msgs::LaserScan toMessage(const perception::LaserScan& s, const std::string& frame,
                                 const ros::Time& stamp) {
  sensor_msgs::LaserScan m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.angle_min = static_cast<float>(s.angle_min);
  m.angle_max = static_cast<float>(s.angle_max);
  m.angle_increment = static_cast<float>(s.angle_increment);
  m.time_increment = static_cast<float>(s.time_increment);
  m.scan_time = static_cast<float>(s.scan_time);
  m.range_min = static_cast<float>(s.range_min);
  m.range_max = static_cast<float>(s.range_max);
  m.ranges = s.ranges;
  m.intensities = s.intensities;
  return m;
}

struct SimulatorParams {
  std::string world_path;
  int seed = 1;
  std::string user = "blindfolded";
  sim::UserBehaviour behaviour = sim::UserBehaviour::kBlindfolded;
  /// The simulated walker's footprint; its corners carry the simulated LiDARs. The controller's
  /// footprint/* must say the same (sim.launch passes one value to both).
  FootprintSettings footprint;
  bool reverse = false;
  double speed_up = 1.0;
  double timeout_s = 120.0;
  double start_delay_s = 1.0;
  bool exit_when_done = false;
  std::string summary_file;
  std::string controller_label;
  double lockstep_period_s = OcpSettings().step_s;  // the controller's T; 0: no lockstep
  double lockstep_timeout_s = 0.5;
  std::string fault = "none";
  std::string fault_lidar_name = "front_right";
  int fault_lidar = 0;  // 0 front-right, 1 rear-left, kBothLidars
  std::string fault_invalid_range = "nan";
  double fault_start_s = 4.0;
  double fault_duration_s = 2.0;
  double fault_valid_fraction = 0.1;
  double fault_spike_factor = 10.0;
  double fault_clock_jump_s = 2.0;
  std::vector<std::string> hold_start_until_subscribed;
};

// The simulator's private parameters (parameter_table.h: a wrong type or an unknown key is
// refused, like the controller's).
std::vector<ros_node::ParameterEntry<SimulatorParams>> parameterTable() {
  using P = SimulatorParams;
  using namespace ros_node;
  return {
      stringParameter<P>("world", [](P& p) -> std::string& { return p.world_path; }),
      intParameter<P>("seed", [](P& p) -> int& { return p.seed; }),
      stringParameter<P>("user", [](P& p) -> std::string& { return p.user; }),
      boolParameter<P>("reverse", [](P& p) -> bool& { return p.reverse; }),
      doubleParameter<P>("footprint/half_length",
                         [](P& p) -> double& { return p.footprint.half_length; }),
      doubleParameter<P>("footprint/half_width",
                         [](P& p) -> double& { return p.footprint.half_width; }),
      doubleParameter<P>("speed_up", [](P& p) -> double& { return p.speed_up; }),
      doubleParameter<P>("timeout_s", [](P& p) -> double& { return p.timeout_s; }),
      doubleParameter<P>("start_delay_s", [](P& p) -> double& { return p.start_delay_s; }),
      boolParameter<P>("exit_when_done", [](P& p) -> bool& { return p.exit_when_done; }),
      stringParameter<P>("summary_file", [](P& p) -> std::string& { return p.summary_file; }),
      stringParameter<P>("controller_label",
                         [](P& p) -> std::string& { return p.controller_label; }),
      doubleParameter<P>("lockstep_period_s", [](P& p) -> double& { return p.lockstep_period_s; }),
      doubleParameter<P>("lockstep_timeout_s",
                         [](P& p) -> double& { return p.lockstep_timeout_s; }),
      stringParameter<P>("fault", [](P& p) -> std::string& { return p.fault; }),
      stringParameter<P>("fault_lidar", [](P& p) -> std::string& { return p.fault_lidar_name; }),
      stringParameter<P>("fault_invalid_range",
                         [](P& p) -> std::string& { return p.fault_invalid_range; }),
      doubleParameter<P>("fault_start_s", [](P& p) -> double& { return p.fault_start_s; }),
      doubleParameter<P>("fault_duration_s", [](P& p) -> double& { return p.fault_duration_s; }),
      doubleParameter<P>("fault_valid_fraction",
                         [](P& p) -> double& { return p.fault_valid_fraction; }),
      doubleParameter<P>("fault_spike_factor",
                         [](P& p) -> double& { return p.fault_spike_factor; }),
      doubleParameter<P>("fault_clock_jump_s",
                         [](P& p) -> double& { return p.fault_clock_jump_s; }),
      stringListParameter<P>("hold_start_until_subscribed",
                             [](P& p) -> std::vector<std::string>& {
                               return p.hold_start_until_subscribed;
                             }),
  };
}

SimulatorParams loadParams(const ros::NodeHandle& pnh) {
  SimulatorParams p;
  p.controller_label = "unknown";
  std::vector<std::string> errors;
  ros_node::readParameters(pnh, parameterTable(), p, errors);
  if (!errors.empty()) {
    std::string text;
    for (const auto& e : errors) text += (text.empty() ? "" : "; ") + e;
    throw std::runtime_error(text);
  }
  if (p.world_path.empty()) throw std::runtime_error("~world (path of a world file) is required");
  if (!sim::parseUserBehaviour(p.user, p.behaviour)) {
    throw std::runtime_error("~user must be blindfolded or sighted, got '" + p.user + "'");
  }
  CbmpcSettings with_footprint;  // the footprint's bounds are the core field table's
  with_footprint.footprint = p.footprint;
  for (const auto& v : with_footprint.validate()) {
    throw std::runtime_error("~" + v.key + ": " + v.message);
  }
  if (!(std::isfinite(p.lockstep_period_s) && p.lockstep_period_s >= 0.0)) {
    throw std::runtime_error("~lockstep_period_s must be finite and >= 0 (0: no lockstep)");
  }
  if (!(std::isfinite(p.lockstep_timeout_s) && p.lockstep_timeout_s > 0.0)) {
    throw std::runtime_error("~lockstep_timeout_s must be finite and > 0");
  }
  static const char* const kFaults[] = {"none",        "lidar_silent", "lidars_silent",
                                        "frozen_stamp", "valid_beams",  "ft_silent",
                                        "wrench_spike", "clock_jump"};
  if (std::find(std::begin(kFaults), std::end(kFaults), p.fault) == std::end(kFaults)) {
    throw std::runtime_error("~fault '" + p.fault + "' is not one of the documented faults");
  }
  const std::string& lidar = p.fault_lidar_name;
  if (lidar != "front_right" && lidar != "rear_left" && lidar != "both") {
    throw std::runtime_error("~fault_lidar must be front_right, rear_left or both");
  }
  p.fault_lidar = lidar == "front_right" ? 0 : lidar == "rear_left" ? 1 : kBothLidars;
  static const char* const kInvalidRanges[] = {"nan", "zero", "negative", "beyond_max"};
  if (std::find(std::begin(kInvalidRanges), std::end(kInvalidRanges), p.fault_invalid_range) ==
      std::end(kInvalidRanges)) {
    throw std::runtime_error("~fault_invalid_range must be nan, zero, negative or beyond_max");
  }
  if (!(std::isfinite(p.fault_start_s) && p.fault_start_s >= 0.0 &&
        std::isfinite(p.fault_duration_s) && p.fault_duration_s >= 0.0 &&
        p.fault_valid_fraction >= 0.0 && p.fault_valid_fraction <= 1.0 &&
        std::isfinite(p.fault_spike_factor) && std::isfinite(p.fault_clock_jump_s) &&
        p.fault_clock_jump_s >= 0.0)) {
    throw std::runtime_error("~fault_* parameters out of range");
  }
  if (p.fault == "clock_jump" && !ros::Time::isSimTime()) {
    throw std::runtime_error("~fault clock_jump needs /use_sim_time (the node owns /clock)");
  }
  if (p.seed < 0) throw std::runtime_error("~seed must be >= 0");
  // Unpaced or much faster, the 40 Hz scans outrun the controller's message handling (their
  // stamps fall behind /clock and the watchdog rightly calls them stale).
  if (!(std::isfinite(p.speed_up) && p.speed_up > 0.0 && p.speed_up <= 10.0)) {
    throw std::runtime_error("~speed_up must be in (0, 10]");
  }
  if (!ros::Time::isSimTime() && p.speed_up != 1.0) {
    throw std::runtime_error("~speed_up != 1 needs /use_sim_time true (the node owns /clock)");
  }
  if (!(std::isfinite(p.timeout_s) && p.timeout_s > 0.0)) {
    throw std::runtime_error("~timeout_s must be finite and > 0");
  }
  if (!(std::isfinite(p.start_delay_s) && p.start_delay_s >= 0.0)) {
    throw std::runtime_error("~start_delay_s must be finite and >= 0");
  }
  return p;
}

class SimulatorNode {
 public:
  SimulatorNode(ros::NodeHandle nh, const ros::NodeHandle& pnh)
      : nh_(nh), params_(loadParams(pnh)), footprint_(params_.footprint) {
    world_ = sim::loadWorldFile(params_.world_path);
    if (params_.reverse) world_ = sim::reversed(world_);
    if (!world_.has_goal) throw std::runtime_error("world " + params_.world_path + " has no goal");
    const auto seed = static_cast<std::uint32_t>(params_.seed);
    sim::SimulatedUserSettings user;
    user.seed = seed;
    if (params_.behaviour == sim::UserBehaviour::kSighted) {
      if (world_.route.empty()) throw std::runtime_error("a sighted user needs the world's route");
      const sim::World* world = &world_.world;
      const FootprintSettings footprint = footprint_;
      user_ = std::make_unique<sim::SimulatedUser>(sim::SimulatedUser::sighted(
          user, world_.route,
          [world, footprint](const sim::WorldPose& pose, const Eigen::Vector2d& direction) {
            return sim::clearanceAhead(*world, footprint, pose, direction);
          }));
    } else {
      user_ = std::make_unique<sim::SimulatedUser>(
          sim::SimulatedUser::blindfolded(user, world_.goal));
    }
    // The same seeds as sim::runTrial, so a node run and a ROS-free trial see the same noise.
    front_ = std::make_unique<sim::LidarSim>(sim::frontRightLidar(footprint_), 2u * seed + 1u);
    rear_ = std::make_unique<sim::LidarSim>(sim::rearLeftLidar(footprint_), 2u * seed + 2u);

    if (ros::Time::isSimTime()) {
      clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 1);
      // A realistic epoch: stamps never start at zero (zero means "no stamp" in ROS).
      now_ = ros::Time(std::floor(ros::WallTime::now().toSec()));
    } else {
      now_ = ros::Time::now();
    }
    base_ = std::make_unique<sim::OmniBase>(sim::OmniBaseSettings(), footprint_, world_.start,
                                            now_.toSec());
    min_clearance_ = world_.world.clearance(base_->pose(), footprint_);

    scan_pub_[0] = nh_.advertise<sensor_msgs::LaserScan>("scan_front_right", 1);
    scan_pub_[1] = nh_.advertise<sensor_msgs::LaserScan>("scan_rear_left", 1);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("ft_sensor/wrench", 1);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 1);
    truth_pub_ = nh_.advertise<nav_msgs::Odometry>("sim/ground_truth", 1);
    clearance_pub_ = nh_.advertise<std_msgs::Float64>("sim/clearance", 1);
    collisions_pub_ = nh_.advertise<std_msgs::Int32>("sim/collisions", 1, true);
    collision_pub_ = nh_.advertise<geometry_msgs::PointStamped>("sim/collision", 10);
    summary_pub_ = nh_.advertise<std_msgs::String>("sim/trial_summary", 1, true);
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("sim/world_markers", 1, true);
    if (!world_.world.grids().empty()) {
      map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("sim/map", 1, true);
    }
    fault_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("sim/fault", 1, true);
    command_received_pub_ = nh_.advertise<geometry_msgs::TwistStamped>("sim/command_received", 10);
    publishFault(false);
    cmd_sub_ = nh_.subscribe("cmd_vel", 1, &SimulatorNode::onCommand, this,
                             ros::TransportHints().tcpNoDelay());
    slack_sub_ = nh_.subscribe("cbmpc/max_slack", 10, &SimulatorNode::onSlack, this);
    publishCollisionCount();
    for (const std::string& topic : params_.hold_start_until_subscribed) {
      if (publisherOf(topic) == nullptr) {
        throw std::runtime_error("~hold_start_until_subscribed: '" + topic +
                                 "' is not a topic this node publishes");
      }
    }
    ROS_INFO_STREAM("simulator: world '" << world_.name << "', " << sim::toString(params_.behaviour)
                    << " user, goal (" << world_.goal.x() << ", " << world_.goal.y() << "), seed "
                    << params_.seed << ", speed-up " << params_.speed_up);
  }

  /// Runs until the trial ends (exit_when_done) or ROS shuts down.
  void run() {
    publishClock();
    markers_pub_.publish(worldMarkers(world_, "odom", now_));
    if (map_pub_) map_pub_.publish(worldMap(world_.world.grids().front(), "odom", now_));
    pace_wall_start_ = ros::WallTime::now();
    pace_sim_start_ = now_;
    const bool sim_time = ros::Time::isSimTime();
    const bool lockstep = sim_time && params_.lockstep_period_s > 0.0;
    const long ticks_per_step =
        std::max(1L, std::lround(params_.lockstep_period_s / kPeriod));
    long ticks = 0;
    while (ros::ok()) {
      ros::spinOnce();
      tick();
      ++ticks;
      if (finished_ && params_.exit_when_done) break;
      if (!sim_time) {
        ros::Duration(kPeriod).sleep();
        continue;
      }
      const std::uint64_t seen = commands_received_;
      publishClock();
      if (lockstep && phase_ < 0) {
        // Not in step yet: wait after every tick; the tick whose clock the controller answers
        // is one of its deadlines, and every ticks_per_step-th tick after it is too.
        if (waitForCommand(seen)) phase_ = ticks % ticks_per_step;
      } else if (lockstep && ticks % ticks_per_step == phase_) {
        if (!waitForCommand(seen)) ++lockstep_timeouts_;
      }
      {
        const ros::WallTime due =
            pace_wall_start_ +
            ros::WallDuration((now_ - pace_sim_start_).toSec() / params_.speed_up);
        const ros::WallDuration wait = due - ros::WallTime::now();
        if (wait > ros::WallDuration(0.0)) wait.sleep();
      }
    }
  }

 private:
  // Lockstep (see the file comment): waits up to lockstep_timeout_s of wall time for a
  // cmd_vel newer than `seen`; true if it came.
  bool waitForCommand(std::uint64_t seen) {
    const ros::WallTime give_up =
        ros::WallTime::now() + ros::WallDuration(params_.lockstep_timeout_s);
    while (ros::ok() && commands_received_ == seen && ros::WallTime::now() < give_up) {
      ros::WallDuration(0.0002).sleep();
      ros::spinOnce();
    }
    return commands_received_ != seen;
  }

  void onCommand(const geometry_msgs::Twist::ConstPtr& m) {
    ++commands_received_;
    geometry_msgs::TwistStamped received;
    received.header.stamp = unjumpedNow();
    received.header.frame_id = "base_link";
    received.twist = *m;
    command_received_pub_.publish(received);
    command_ = Input(m->linear.x, m->linear.y, m->angular.z);
    if (!command_.allFinite()) command_.setZero();  // a base never executes NaN
    command_time_ = now_;
    if (trial_start_.isZero() && !subscribersMissing()) {
      trial_start_ = now_ + ros::Duration(params_.start_delay_s);
      ROS_INFO_STREAM("simulator: first cmd_vel; the user starts pushing in "
                      << params_.start_delay_s << " s");
    }
  }

  /// True while a topic of ~hold_start_until_subscribed has no subscriber yet (logged once).
  bool subscribersMissing() {
    for (const std::string& topic : params_.hold_start_until_subscribed) {
      const ros::Publisher* pub = publisherOf(topic);  // checked at construction
      if (pub->getNumSubscribers() == 0) {
        ROS_INFO_STREAM_ONCE("simulator: the trial waits for a subscriber of " << pub->getTopic());
        return true;
      }
    }
    return false;
  }

  const ros::Publisher* publisherOf(const std::string& topic) const {
    const std::string resolved = nh_.resolveName(topic);
    for (const ros::Publisher* pub :
         {&scan_pub_[0], &scan_pub_[1], &wrench_pub_, &odom_pub_, &truth_pub_, &clearance_pub_,
          &collisions_pub_, &collision_pub_, &summary_pub_, &markers_pub_, &map_pub_, &fault_pub_,
          &command_received_pub_}) {
      if (pub->getTopic() == resolved) return pub;
    }
    return nullptr;
  }

  void onSlack(const std_msgs::Float64::ConstPtr& m) {
    if (std::isfinite(m->data)) max_slack_ = std::max(max_slack_, m->data);
  }

  void publishClock() {
    if (!clock_pub_) return;
    rosgraph_msgs::Clock c;
    c.clock = now_;
    clock_pub_.publish(c);
  }

  void tick() {
    if (ros::Time::isSimTime()) {
      now_ += ros::Duration(kPeriod);
    } else {
      now_ = ros::Time::now();
    }
    const bool fresh = !command_time_.isZero() && (now_ - command_time_).toSec() <= kCommandTimeout;
    const sim::WorldPose before = base_->pose();
    base_->step(world_.world, fresh ? command_ : Input::Zero(), kPeriod);
    const sim::WorldPose& pose = base_->pose();
    const bool running = !finished_ && !trial_start_.isZero() && now_ >= trial_start_;
    Wrench w = Wrench::Zero();
    if (running) {
      w = user_->wrench(now_.toSec(), pose, base_->velocity());
      path_length_ += (pose.head<2>() - before.head<2>()).norm();
    }
    const double clearance = world_.world.clearance(pose, footprint_);
    if (running) min_clearance_ = std::min(min_clearance_, clearance);

    const bool fault = updateFault(running);
    const sim::LegModel legs;
    const char* frames[2] = {"lidar_front_right", "lidar_rear_left"};
    sim::LidarSim* lidars[2] = {front_.get(), rear_.get()};
    for (int l = 0; l < 2; ++l) {
      sensor_msgs::LaserScan scan =
          toMessage(lidars[l]->scan(world_.world, pose, legs, now_.toSec()), frames[l], now_);
      const bool hit = fault && (l == params_.fault_lidar || params_.fault_lidar == kBothLidars ||
                                 params_.fault == "lidars_silent");
      if (hit && (params_.fault == "lidar_silent" || params_.fault == "lidars_silent")) continue;
      if (hit && params_.fault == "frozen_stamp") scan.header.stamp = fault_began_;
      if (hit && params_.fault == "valid_beams") {
        // Exactly ceil(n f) beams stay valid, spread evenly (beam i is kept when the running
        // count ceil((i + 1) f) steps up), so the fraction is known, not drawn.
        const double f = params_.fault_valid_fraction;
        const std::string& spoil = params_.fault_invalid_range;
        const float spoilt = spoil == "zero"       ? 0.0f
                             : spoil == "negative" ? -1.0f
                             : spoil == "beyond_max" ? scan.range_max + 1.0f
                                                     : std::numeric_limits<float>::quiet_NaN();
        for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
          const bool keep = std::ceil((static_cast<double>(i) + 1.0) * f - 1e-9) >
                            std::ceil(static_cast<double>(i) * f - 1e-9);
          if (!keep) scan.ranges[i] = spoilt;
        }
      }
      scan_pub_[l].publish(scan);
    }
    if (fault && params_.fault == "wrench_spike") w *= params_.fault_spike_factor;

    geometry_msgs::WrenchStamped wrench;
    wrench.header.stamp = now_;
    wrench.header.frame_id = "ft_sensor";  // robot.launch mounts it without rotation
    wrench.wrench.force.x = w.x();
    wrench.wrench.force.y = w.y();
    wrench.wrench.torque.z = w.z();
    if (!(fault && params_.fault == "ft_silent")) wrench_pub_.publish(wrench);

    geometry_msgs::TransformStamped t;
    t.header.stamp = now_;
    t.header.frame_id = "odom";
    t.child_frame_id = "base_link";
    t.transform.translation.x = pose.x();
    t.transform.translation.y = pose.y();
    t.transform.rotation.z = std::sin(0.5 * pose.z());
    t.transform.rotation.w = std::cos(0.5 * pose.z());
    tf_.sendTransform(t);

    nav_msgs::Odometry odom;
    odom.header = t.header;
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = pose.x();
    odom.pose.pose.position.y = pose.y();
    odom.pose.pose.orientation = t.transform.rotation;
    odom.twist.twist.linear.x = base_->velocity().x();
    odom.twist.twist.linear.y = base_->velocity().y();
    odom.twist.twist.angular.z = base_->velocity().z();
    odom_pub_.publish(odom);
    truth_pub_.publish(odom);
    std_msgs::Float64 c;
    c.data = clearance;
    clearance_pub_.publish(c);

    const std::size_t collisions = base_->collisions().size();
    if (collisions != reported_collisions_) {
      for (std::size_t k = reported_collisions_; k < collisions; ++k) {
        const sim::CollisionEvent& e = base_->collisions()[k];
        geometry_msgs::PointStamped where;
        where.header.stamp = ros::Time(e.time_s);
        where.header.frame_id = "odom";
        where.point.x = e.pose.x();
        where.point.y = e.pose.y();
        collision_pub_.publish(where);
        ROS_WARN_STREAM("simulator: collision " << k + 1 << " at (" << e.pose.x() << ", "
                                                << e.pose.y() << ") with obstacle " << e.obstacle);
      }
      reported_collisions_ = collisions;
      publishCollisionCount();
    }

    if (running) {
      const double elapsed = (now_ - trial_start_).toSec();
      if (user_->reachedGoal() || elapsed >= params_.timeout_s) finish(elapsed);
    }
  }

  // Starts and ends the configured fault; true while it is active. A clock jump happens once,
  // at the start.
  bool updateFault(bool running) {
    if (params_.fault == "none" || !running) return fault_active_;
    const double since_start = (now_ - trial_start_).toSec();
    if (!fault_done_ && !fault_active_ && since_start >= params_.fault_start_s) {
      fault_active_ = true;
      fault_began_ = now_;
      fault_ends_ = now_ + ros::Duration(params_.fault_duration_s);
      ROS_WARN_STREAM("simulator: fault '" << params_.fault << "' starts");
      if (params_.fault == "clock_jump") {
        now_ -= ros::Duration(params_.fault_clock_jump_s);
        clock_jumped_s_ += params_.fault_clock_jump_s;
        trial_start_ -= ros::Duration(params_.fault_clock_jump_s);  // the trial keeps its length
        fault_ends_ = now_ + ros::Duration(params_.fault_duration_s);
        pace_wall_start_ = ros::WallTime::now();  // pace on from here, not catch up 2 s
        pace_sim_start_ = now_;
        phase_ = -1;  // the controller's timer restarts on the jumped clock: find it again
      }
      publishFault(true);
    } else if (fault_active_ && now_ >= fault_ends_) {
      fault_active_ = false;
      fault_done_ = true;
      ROS_WARN_STREAM("simulator: fault '" << params_.fault << "' ends");
      publishFault(false);
    }
    return fault_active_;
  }

  /// Simulated time as if no clock jump had been injected: never runs backwards.
  ros::Time unjumpedNow() const { return now_ + ros::Duration(clock_jumped_s_); }

  void publishFault(bool active) {
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = unjumpedNow();
    diagnostic_msgs::DiagnosticStatus s;
    s.name = "simulator: injected fault";
    s.hardware_id = params_.fault;
    s.level = active ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
    s.message = active ? "active" : "inactive";
    a.status.push_back(s);
    fault_pub_.publish(a);
  }

  void publishCollisionCount() {
    std_msgs::Int32 c;
    c.data = static_cast<int>(reported_collisions_);
    collisions_pub_.publish(c);
  }

  void finish(double elapsed_s) {
    finished_ = true;
    std::ostringstream line;
    line.precision(4);
    line << "controller=" << params_.controller_label << " world=" << world_.name
         << " user=" << sim::toString(params_.behaviour) << " seed=" << params_.seed
         << " reached=" << (user_->reachedGoal() ? "yes" : "no") << " time_s=" << elapsed_s
         << " collisions=" << reported_collisions_ << " min_clearance_m=" << min_clearance_
         << " max_slack=" << max_slack_ << " path_length_m=" << path_length_
         << " final_x=" << base_->pose().x() << " final_y=" << base_->pose().y()
         << " final_theta=" << base_->pose().z() << " lockstep_timeouts=" << lockstep_timeouts_;
    ROS_INFO_STREAM("simulator: TRIAL " << line.str());
    char outcome[160];
    if (user_->reachedGoal()) {
      std::snprintf(outcome, sizeof outcome, "reached B in %.1f s", elapsed_s);
    } else {
      std::snprintf(outcome, sizeof outcome, "B not reached: %.1f s, %.2f m from B", elapsed_s,
                    (base_->pose().head<2>() - world_.goal).norm());
    }
    std::string shown = outcome;
    if (reported_collisions_ > 0) shown += ", " + std::to_string(reported_collisions_) + " collision(s)";
    // At the walker's right, 1.2 m out: the controller's status text stands at its left.
    const sim::WorldPose& pose = base_->pose();
    const Point2 right(pose.x() + 1.2 * std::sin(pose.z()), pose.y() - 1.2 * std::cos(pose.z()));
    markers_pub_.publish(worldMarkers(world_, "odom", now_, shown, right));
    ROS_INFO_STREAM("simulator: " << shown);
    std_msgs::String s;
    s.data = line.str();
    summary_pub_.publish(s);
    if (!params_.summary_file.empty()) {
      std::ofstream out(params_.summary_file);
      out << line.str() << '\n';
      if (!out) ROS_ERROR_STREAM("simulator: cannot write " << params_.summary_file);
    }
    // Latched topics need a moment to reach late subscribers before the node exits.
    if (params_.exit_when_done) ros::WallDuration(0.5).sleep();
  }

  ros::NodeHandle nh_;
  SimulatorParams params_;
  FootprintSettings footprint_;  // ~footprint/*: the walker's, as the controller's
  sim::WorldFile world_;
  std::unique_ptr<sim::SimulatedUser> user_;
  std::unique_ptr<sim::LidarSim> front_;
  std::unique_ptr<sim::LidarSim> rear_;
  std::unique_ptr<sim::OmniBase> base_;
  ros::Publisher clock_pub_;
  ros::Publisher scan_pub_[2];
  ros::Publisher wrench_pub_;
  ros::Publisher odom_pub_;
  ros::Publisher truth_pub_;
  ros::Publisher clearance_pub_;
  ros::Publisher collisions_pub_;
  ros::Publisher collision_pub_;
  ros::Publisher summary_pub_;
  ros::Publisher markers_pub_;
  ros::Publisher map_pub_;  // advertised only when the world has an occupancy grid
  ros::Publisher fault_pub_;
  ros::Publisher command_received_pub_;
  ros::Subscriber cmd_sub_;
  ros::Subscriber slack_sub_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Time now_;
  Input command_ = Input::Zero();
  ros::Time command_time_;
  ros::Time trial_start_;
  bool finished_ = false;
  std::size_t reported_collisions_ = 0;
  double min_clearance_ = std::numeric_limits<double>::infinity();
  double max_slack_ = 0.0;
  double path_length_ = 0.0;
  std::uint64_t commands_received_ = 0;
  int lockstep_timeouts_ = 0;  // due commands that did not come within lockstep_timeout_s
  long phase_ = -1;  // ticks % ticks_per_step at the controller's deadlines; -1: not known yet
  ros::WallTime pace_wall_start_;  // speed_up pacing: wall and simulated time it counts from
  ros::Time pace_sim_start_;
  bool fault_active_ = false;
  bool fault_done_ = false;
  double clock_jumped_s_ = 0.0;  // injected clock jumps so far (added back by unjumpedNow)
  ros::Time fault_began_;
  ros::Time fault_ends_;
};

}  // namespace
}  // namespace ros_node
}  // namespace iwander_cbmpc

int main(int argc, char** argv) {
  if (const auto status = iwander_cbmpc::ros_node::exitStatusBeforeInit(
          argc, argv, "cbmpc_simulator_node", iwander_cbmpc::ros_node::kUsage)) {
    return *status;
  }
  ros::init(argc, argv, "cbmpc_simulator");
  // The handles outlive the node: when the last NodeHandle goes, roscpp shuts down and with it
  // rosconsole, and the reason a bad parameter stops the node would never be printed.
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    iwander_cbmpc::ros_node::SimulatorNode node(nh, private_nh);
    node.run();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("cbmpc_simulator: " << e.what());
    return 1;
  }
  return 0;
}
