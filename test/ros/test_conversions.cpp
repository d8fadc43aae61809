// The node's message conversions (src/ros/conversions.h): what the fuzz harness of the ROS
// inputs relies on being the node's own code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "conversions.h"

namespace {

using namespace iwander_cbmpc;

geometry_msgs::Transform transform(double x, double y, double z, const Eigen::Quaterniond& q) {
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

Eigen::Quaterniond yaw(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
}

TEST(Conversions, ScanFieldByField) {
  sensor_msgs::LaserScan m;
  m.header.stamp = ros::Time(1234, 500000000);
  m.angle_min = -1.5f;
  m.angle_max = 3.0f;
  m.angle_increment = 0.25f;
  m.time_increment = 1e-4f;
  m.scan_time = 0.025f;
  m.range_min = 0.06f;
  m.range_max = 5.0f;
  m.ranges = {1.0f, -std::numeric_limits<float>::infinity(), std::nanf("")};
  m.intensities = {7.0f, 8.0f, 9.0f};
  const perception::LaserScan s = ros_node::toScan(m);
  EXPECT_EQ(s.angle_min, m.angle_min);
  EXPECT_EQ(s.angle_max, m.angle_max);
  EXPECT_EQ(s.angle_increment, m.angle_increment);
  EXPECT_EQ(s.time_increment, m.time_increment);
  EXPECT_EQ(s.scan_time, m.scan_time);
  EXPECT_EQ(s.range_min, m.range_min);
  EXPECT_EQ(s.range_max, m.range_max);
  ASSERT_EQ(s.ranges.size(), 3u);
  EXPECT_EQ(s.ranges[1], -std::numeric_limits<float>::infinity());  // REP 117: kept as is
  EXPECT_TRUE(std::isnan(s.ranges[2]));
  EXPECT_EQ(s.intensities, m.intensities);
  EXPECT_DOUBLE_EQ(s.stamp_s, 1234.5);
}

TEST(Conversions, ValidBeamFractionIsReturnsTooCloseAndNoReturnAgainstTheMessagesLimits) {
  sensor_msgs::LaserScan m;
  EXPECT_EQ(ros_node::validBeamFraction(m), 0.0);
  m.range_min = 0.06f;
  m.range_max = 5.0f;
  const float inf = std::numeric_limits<float>::infinity();
  m.ranges = {1.0f, std::nanf(""), inf, -inf};
  EXPECT_DOUBLE_EQ(ros_node::validBeamFraction(m), 0.75);
  // A LiDAR reading zeros, negatives or beyond range_max measures nothing.
  m.ranges = {0.0f, -1.0f, 5.5f, 0.05f, 0.06f, 5.0f};
  EXPECT_DOUBLE_EQ(ros_node::validBeamFraction(m), 2.0 / 6.0);
  m.ranges.assign(1081, 0.0f);
  EXPECT_EQ(ros_node::validBeamFraction(m), 0.0);
}

TEST(Conversions, FrameMismatchIgnoresOnlyALeadingSlash) {
  EXPECT_EQ(ros_node::frameMismatch("lidar_front_right", "lidar_front_right"), "");
  EXPECT_EQ(ros_node::frameMismatch("/lidar_front_right", "lidar_front_right"), "");
  EXPECT_EQ(ros_node::frameMismatch("lidar_front_right", "/lidar_front_right"), "");
  EXPECT_EQ(ros_node::frameMismatch("laser", "lidar_front_right"),
            "frame_id 'laser' is not 'lidar_front_right'");
  EXPECT_NE(ros_node::frameMismatch("", "lidar_front_right"), "");
  EXPECT_NE(ros_node::frameMismatch("lidar_rear_left", "lidar_front_right"), "");
  EXPECT_NE(ros_node::frameMismatch("Lidar_front_right", "lidar_front_right"), "");
}

TEST(Conversions, MountIsTranslationAndYawOfTheSensorAxis) {
  const perception::MountPose m = ros_node::toMount(transform(0.45, -0.40, 0.30, yaw(-M_PI / 2)));
  EXPECT_DOUBLE_EQ(m.x, 0.45);
  EXPECT_DOUBLE_EQ(m.y, -0.40);
  EXPECT_DOUBLE_EQ(m.z, 0.30);
  EXPECT_NEAR(m.yaw, -M_PI / 2, 1e-12);
  // Upside down (roll pi) and yawed: the scan plane's x axis still points along the yaw.
  const Eigen::Quaterniond flipped = yaw(0.3) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(ros_node::toMount(transform(0, 0, 0, flipped)).yaw, 0.3, 1e-12);
}

TEST(Conversions, WrenchAboutTheBaseOrigin) {
  geometry_msgs::Wrench w;
  w.force.x = 10.0;
  w.force.y = 2.0;
  w.force.z = -5.0;
  w.torque.x = 0.5;
  w.torque.y = -0.5;
  w.torque.z = 1.0;
  // Already in the base frame: planar force and yaw torque unchanged.
  const Wrench in_base = ros_node::wrenchInBase(w, nullptr);
  EXPECT_EQ(in_base, Wrench(10.0, 2.0, 1.0));
  // Sensor turned 90 deg and 0.1 m ahead, 1 m up: F_b = R F, tau_b = R tau + t x F_b.
  const geometry_msgs::Transform t = transform(0.1, 0.0, 1.0, yaw(M_PI / 2));
  const Wrench b = ros_node::wrenchInBase(w, &t);
  // R F = (-2, 10, -5); R tau = (0.5, 0.5, 1); t x F_b = (0 * -5 - 1 * 10, 1 * -2 - 0.1 * -5,
  // 0.1 * 10 - 0 * -2) = (-10, -1.5, 1).
  EXPECT_NEAR(b.x(), -2.0, 1e-12);
  EXPECT_NEAR(b.y(), 10.0, 1e-12);
  EXPECT_NEAR(b.z(), 1.0 + 1.0, 1e-12);
}

}  // namespace
