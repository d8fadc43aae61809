// cbmpc_simulator_node: the ROS face of the ROS-free simulator core (sim/). It loads a world
// file, runs the omnidirectional base, both LiDARs and the simulated user at 40 Hz, and
// publishes what the robot's drivers would: both LaserScans, the FT wrench (WrenchStamped in
// the sensor frame), Odometry and TF odom -> base_link (REP 105). It subscribes to cmd_vel and,
// like a base driver, stops on a command older than 0.25 s. The static mounts come from
// robot.launch, as on the robot.
//
// Time: under /use_sim_time the node owns the clock. It publishes /clock itself, one period
// after another, paced at most at speed_up times real time (speed_up 0: unpaced), and in
// lockstep with the controller: once a command is due (lockstep_period_s, the controller's
// period T, after the last cmd_vel) the clock waits for the next cmd_vel, up to
// lockstep_timeout_s of wall time (then it goes on, and the base's command timeout stops a
// walker whose controller died). So a loaded machine slows the run down instead of starving
// the controller, and a trial's outcome does not depend on the machine's speed. Without
// /use_sim_time it runs on the wall clock and speed_up must be 1.
//
// The trial: the user starts pushing start_delay_s after the first cmd_vel arrives (so a
// controller that is still starting does not make a blindfolded user feel "blocked"), and the
// trial ends when the user reaches the goal or after timeout_s. Then the node logs one
// summary line, publishes it latched on sim/trial_summary, writes it to summary_file if given,
// and exits when exit_when_done (sim.launch makes the node required, so the launch ends).
//
// The simulator's odometry is perfect: the odom frame is the world frame of the world file.
// Extra topics for tests and tools: sim/ground_truth (Odometry), sim/collisions (Int32, latched
// count), sim/collision (PointStamped per new contact, where the base stopped), sim/clearance
// (Float64, exact footprint-to-world distance), sim/world_markers (latched MarkerArray).
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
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
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "iwander_cbmpc/sim/world.h"
#include "world_markers.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

constexpr double kPeriod = 0.025;         // LiDARs, base and user at 40 Hz [s]
constexpr double kCommandTimeout = 0.25;  // like a base driver: stale cmd_vel stops [s]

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
  sim::UserBehaviour behaviour = sim::UserBehaviour::kBlindfolded;
  bool reverse = false;
  double speed_up = 1.0;
  double timeout_s = 120.0;
  double start_delay_s = 1.0;
  bool exit_when_done = false;
  std::string summary_file;
  std::string controller_label;
  double lockstep_period_s = OcpSettings().step_s;  // the controller's T; 0: no lockstep
  double lockstep_timeout_s = 0.5;
};

SimulatorParams loadParams(const ros::NodeHandle& pnh) {
  SimulatorParams p;
  if (!pnh.getParam("world", p.world_path)) {
    throw std::runtime_error("~world (path of a world file) is required");
  }
  pnh.param("seed", p.seed, p.seed);
  std::string user = "blindfolded";
  pnh.param("user", user, user);
  if (!sim::parseUserBehaviour(user, p.behaviour)) {
    throw std::runtime_error("~user must be blindfolded or sighted, got '" + user + "'");
  }
  pnh.param("reverse", p.reverse, p.reverse);
  pnh.param("speed_up", p.speed_up, p.speed_up);
  pnh.param("timeout_s", p.timeout_s, p.timeout_s);
  pnh.param("start_delay_s", p.start_delay_s, p.start_delay_s);
  pnh.param("exit_when_done", p.exit_when_done, p.exit_when_done);
  pnh.param("summary_file", p.summary_file, p.summary_file);
  pnh.param("controller_label", p.controller_label, std::string("unknown"));
  pnh.param("lockstep_period_s", p.lockstep_period_s, p.lockstep_period_s);
  pnh.param("lockstep_timeout_s", p.lockstep_timeout_s, p.lockstep_timeout_s);
  if (!(std::isfinite(p.lockstep_period_s) && p.lockstep_period_s >= 0.0)) {
    throw std::runtime_error("~lockstep_period_s must be finite and >= 0 (0: no lockstep)");
  }
  if (!(std::isfinite(p.lockstep_timeout_s) && p.lockstep_timeout_s > 0.0)) {
    throw std::runtime_error("~lockstep_timeout_s must be finite and > 0");
  }
  if (p.seed < 0) throw std::runtime_error("~seed must be >= 0");
  if (!(std::isfinite(p.speed_up) && p.speed_up >= 0.0)) {
    throw std::runtime_error("~speed_up must be finite and >= 0 (0: as fast as possible)");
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
      : nh_(nh), params_(loadParams(pnh)) {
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
    front_ = std::make_unique<sim::LidarSim>(sim::frontRightLidar(), 2u * seed + 1u);
    rear_ = std::make_unique<sim::LidarSim>(sim::rearLeftLidar(), 2u * seed + 2u);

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
    cmd_sub_ = nh_.subscribe("cmd_vel", 1, &SimulatorNode::onCommand, this);
    slack_sub_ = nh_.subscribe("cbmpc/max_slack", 10, &SimulatorNode::onSlack, this);
    publishCollisionCount();
    ROS_INFO_STREAM("simulator: world '" << world_.name << "', " << sim::toString(params_.behaviour)
                    << " user, goal (" << world_.goal.x() << ", " << world_.goal.y() << "), seed "
                    << params_.seed << ", speed-up " << params_.speed_up);
  }

  /// Runs until the trial ends (exit_when_done) or ROS shuts down.
  void run() {
    publishClock();
    markers_pub_.publish(worldMarkers(world_, "odom", now_));
    const ros::WallTime wall_start = ros::WallTime::now();
    const ros::Time sim_start = now_;
    while (ros::ok()) {
      ros::spinOnce();
      tick();
      if (finished_ && params_.exit_when_done) break;
      if (ros::Time::isSimTime()) {
        waitForDueCommand();
        if (params_.speed_up > 0.0) {
          const ros::WallTime due =
              wall_start + ros::WallDuration((now_ - sim_start).toSec() / params_.speed_up);
          const ros::WallDuration wait = due - ros::WallTime::now();
          if (wait > ros::WallDuration(0.0)) wait.sleep();
        }
      } else {
        ros::Duration(kPeriod).sleep();
      }
    }
  }

 private:
  // Lockstep (see the file comment): blocks while a command is due and has not come.
  void waitForDueCommand() {
    if (params_.lockstep_period_s <= 0.0 || command_time_.isZero()) return;
    constexpr double kEpsilon = 1e-6;  // the clock advances in exact periods of 25 ms
    if ((now_ - command_time_).toSec() < params_.lockstep_period_s - kEpsilon) return;
    const std::uint64_t seen = commands_received_;
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(params_.lockstep_timeout_s);
    while (ros::ok() && commands_received_ == seen && ros::WallTime::now() < give_up) {
      ros::WallDuration(0.0002).sleep();
      ros::spinOnce();
    }
    if (commands_received_ == seen) ++lockstep_timeouts_;
  }

  void onCommand(const geometry_msgs::Twist::ConstPtr& m) {
    ++commands_received_;
    command_ = Input(m->linear.x, m->linear.y, m->angular.z);
    if (!command_.allFinite()) command_.setZero();  // a base never executes NaN
    command_time_ = now_;
    if (trial_start_.isZero()) {
      trial_start_ = now_ + ros::Duration(params_.start_delay_s);
      ROS_INFO_STREAM("simulator: first cmd_vel; the user starts pushing in "
                      << params_.start_delay_s << " s");
    }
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

    const sim::LegModel legs;
    scan_pub_[0].publish(
        toMessage(front_->scan(world_.world, pose, legs, now_.toSec()), "lidar_front_right", now_));
    scan_pub_[1].publish(
        toMessage(rear_->scan(world_.world, pose, legs, now_.toSec()), "lidar_rear_left", now_));

    geometry_msgs::WrenchStamped wrench;
    wrench.header.stamp = now_;
    wrench.header.frame_id = "ft_sensor";  // robot.launch mounts it without rotation
    wrench.wrench.force.x = w.x();
    wrench.wrench.force.y = w.y();
    wrench.wrench.torque.z = w.z();
    wrench_pub_.publish(wrench);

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

    // The clock last: a controller step it triggers finds this tick's scans already queued.
    publishClock();

    if (running) {
      const double elapsed = (now_ - trial_start_).toSec();
      if (user_->reachedGoal() || elapsed >= params_.timeout_s) finish(elapsed);
    }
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
  FootprintSettings footprint_;  // the walker's, as in the controller (paper Table II)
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
};

}  // namespace
}  // namespace ros_node
}  // namespace iwander_cbmpc

int main(int argc, char** argv) {
  ros::init(argc, argv, "cbmpc_simulator");
  try {
    iwander_cbmpc::ros_node::SimulatorNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    node.run();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("cbmpc_simulator: " << e.what());
    return 1;
  }
  return 0;
}
