// cbmpc_simulator_node: the ROS face of the ROS-free simulator core (sim/). It loads a world
// file, runs the omnidirectional base and both LiDARs at 40 Hz of ROS time, has a simulated user
// push through the trunk support, and publishes what the robot's drivers would: both
// LaserScans, the FT wrench (WrenchStamped in the sensor frame), Odometry and TF odom ->
// base_link (REP 105), plus the collision count. It subscribes to cmd_vel. The static mounts
// come from robot.launch, as on the robot.
//
// Not done yet (issue 4): /clock and faster than real time, world markers, a sighted user's
// waypoints from the world file.
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Int32.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <memory>
#include <string>

#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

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

class SimulatorNode {
 public:
  SimulatorNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
    std::string world_path;
    if (!pnh.getParam("world", world_path)) {
      throw std::runtime_error("~world (path of a world file) is required");
    }
    world_ = sim::loadWorldFile(world_path);
    if (!world_.has_goal) throw std::runtime_error("world " + world_path + " has no goal B");
    int seed = 1;
    pnh.param("seed", seed, 1);
    sim::SimulatedUserSettings user;
    user.seed = static_cast<std::uint32_t>(seed);
    user_ = std::make_unique<sim::SimulatedUser>(sim::SimulatedUser::blindfolded(user, world_.goal));
    front_ = std::make_unique<sim::LidarSim>(sim::frontRightLidar(), 2u * seed + 1u);
    rear_ = std::make_unique<sim::LidarSim>(sim::rearLeftLidar(), 2u * seed + 2u);
    base_ = std::make_unique<sim::OmniBase>(sim::OmniBaseSettings(), FootprintSettings(),
                                            world_.start, ros::Time::now().toSec());
    scan_pub_[0] = nh_.advertise<sensor_msgs::LaserScan>("scan_front_right", 1);
    scan_pub_[1] = nh_.advertise<sensor_msgs::LaserScan>("scan_rear_left", 1);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("ft_sensor/wrench", 1);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 1);
    collisions_pub_ = nh_.advertise<std_msgs::Int32>("sim/collisions", 1, true);
    cmd_sub_ = nh_.subscribe("cmd_vel", 1, &SimulatorNode::onCommand, this);
    timer_ = nh_.createTimer(ros::Duration(kPeriod), &SimulatorNode::onTick, this);
    ROS_INFO_STREAM("simulator: world '" << world_.name << "', goal (" << world_.goal.x() << ", "
                                         << world_.goal.y() << "), seed " << seed);
  }

 private:
  static constexpr double kPeriod = 0.025;      // LiDARs, base and user at 40 Hz [s]
  static constexpr double kCommandTimeout = 0.25;  // like a base driver: stale cmd_vel stops [s]

  void onCommand(const geometry_msgs::Twist::ConstPtr& m) {
    command_ = Input(m->linear.x, m->linear.y, m->angular.z);
    if (!command_.allFinite()) command_.setZero();  // a base never executes NaN
    command_time_ = ros::Time::now();
  }

  void onTick(const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    const bool fresh = (now - command_time_).toSec() <= kCommandTimeout;
    base_->step(world_.world, fresh ? command_ : Input::Zero(), kPeriod);
    const sim::WorldPose& pose = base_->pose();
    const Wrench w = user_->wrench(now.toSec(), pose, base_->velocity());

    const sim::LegModel legs;
    scan_pub_[0].publish(
        toMessage(front_->scan(world_.world, pose, legs, now.toSec()), "lidar_front_right", now));
    scan_pub_[1].publish(
        toMessage(rear_->scan(world_.world, pose, legs, now.toSec()), "lidar_rear_left", now));

    geometry_msgs::WrenchStamped wrench;
    wrench.header.stamp = now;
    wrench.header.frame_id = "ft_sensor";  // robot.launch mounts it without rotation
    wrench.wrench.force.x = w.x();
    wrench.wrench.force.y = w.y();
    wrench.wrench.torque.z = w.z();
    wrench_pub_.publish(wrench);

    geometry_msgs::TransformStamped t;
    t.header.stamp = now;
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

    const int collisions = static_cast<int>(base_->collisions().size());
    if (collisions != last_collisions_) {
      last_collisions_ = collisions;
      std_msgs::Int32 c;
      c.data = collisions;
      collisions_pub_.publish(c);
      if (collisions > 0) {
        ROS_WARN_STREAM("simulator: collision " << collisions << " at (" << pose.x() << ", "
                                                << pose.y() << ")");
      }
    }
  }

  ros::NodeHandle nh_;
  sim::WorldFile world_;
  std::unique_ptr<sim::SimulatedUser> user_;
  std::unique_ptr<sim::LidarSim> front_;
  std::unique_ptr<sim::LidarSim> rear_;
  std::unique_ptr<sim::OmniBase> base_;
  ros::Publisher scan_pub_[2];
  ros::Publisher wrench_pub_;
  ros::Publisher odom_pub_;
  ros::Publisher collisions_pub_;
  ros::Subscriber cmd_sub_;
  ros::Timer timer_;
  tf2_ros::TransformBroadcaster tf_;
  Input command_ = Input::Zero();
  ros::Time command_time_;
  int last_collisions_ = -1;
};

}  // namespace
}  // namespace ros_node
}  // namespace iwander_cbmpc

int main(int argc, char** argv) {
  ros::init(argc, argv, "cbmpc_simulator");
  try {
    iwander_cbmpc::ros_node::SimulatorNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("cbmpc_simulator: " << e.what());
    return 1;
  }
  return 0;
}
