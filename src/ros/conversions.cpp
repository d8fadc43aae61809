#include "conversions.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>

namespace iwander_cbmpc {
namespace ros_node {
namespace {

Eigen::Quaterniond toEigen(const geometry_msgs::Quaternion& q) {
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

}  // namespace

perception::LaserScan toScan(const sensor_msgs::LaserScan& m) {
  perception::LaserScan s;
  s.angle_min = m.angle_min;
  s.angle_max = m.angle_max;
  s.angle_increment = m.angle_increment;
  s.time_increment = m.time_increment;
  s.scan_time = m.scan_time;
  s.range_min = m.range_min;
  s.range_max = m.range_max;
  s.ranges = m.ranges;
  s.intensities = m.intensities;
  s.stamp_s = m.header.stamp.toSec();
  return s;
}

std::string frameMismatch(const std::string& frame_id, const std::string& expected) {
  const auto bare = [](const std::string& f) {
    return !f.empty() && f.front() == '/' ? f.substr(1) : f;
  };
  if (bare(frame_id) == bare(expected)) return std::string();
  return "frame_id '" + frame_id + "' is not '" + expected + "'";
}

double validBeamFraction(const sensor_msgs::LaserScan& m) {
  return perception::validBeamFraction(m.ranges, m.range_min, m.range_max);
}

perception::MountPose toMount(const geometry_msgs::Transform& base_from_sensor) {
  const Eigen::Vector3d x_axis = toEigen(base_from_sensor.rotation) * Eigen::Vector3d::UnitX();
  perception::MountPose mount;
  mount.x = base_from_sensor.translation.x;
  mount.y = base_from_sensor.translation.y;
  mount.z = base_from_sensor.translation.z;
  mount.yaw = std::atan2(x_axis.y(), x_axis.x());
  return mount;
}

Wrench wrenchInBase(const geometry_msgs::Wrench& w, const geometry_msgs::Transform* base_from_sensor) {
  Eigen::Vector3d force(w.force.x, w.force.y, w.force.z);
  Eigen::Vector3d torque(w.torque.x, w.torque.y, w.torque.z);
  if (base_from_sensor != nullptr) {
    const Eigen::Quaterniond q = toEigen(base_from_sensor->rotation);
    const Eigen::Vector3d t(base_from_sensor->translation.x, base_from_sensor->translation.y,
                            base_from_sensor->translation.z);
    force = q * force;
    torque = q * torque + t.cross(force);
  }
  return Wrench(force.x(), force.y(), torque.z());
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
