// Every message-to-core conversion of the controller node, in one place and free of roscpp
// (message headers only): the node calls these, and so does the fuzz harness of the ROS inputs
// (fuzz/fuzz_ros_inputs.cpp), which feeds them roscpp-deserialised random bytes.
#pragma once

#include <geometry_msgs/Transform.h>
#include <geometry_msgs/Wrench.h>
#include <sensor_msgs/LaserScan.h>

#include <string>

#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/perception/scan_fusion.h"

namespace iwander_cbmpc {
namespace ros_node {

/// sensor_msgs/LaserScan field by field; the fusion validates it (ScanFusion::check).
perception::LaserScan toScan(const sensor_msgs::LaserScan& m);

/// Why a message's frame is not the expected one (tf2 frame ids, a leading '/' ignored); empty
/// when it is.
std::string frameMismatch(const std::string& frame_id, const std::string& expected);

/// perception::validBeamFraction of the message against its own range limits [-]: NaN, zeros,
/// negatives and values beyond range_max are not valid; 0 for a scan without beams.
double validBeamFraction(const sensor_msgs::LaserScan& m);

/// A LiDAR mount from the tf transform base <- sensor: translation, and the yaw of the sensor's
/// x axis in the base frame (the scan plane is taken as horizontal, scan_fusion.h).
perception::MountPose toMount(const geometry_msgs::Transform& base_from_sensor);

/// The FT sensor's wrench about the base origin in the base frame,
///   F_b = R F,  tau_b = R tau + t x F_b,
/// with (R, t) = `base_from_sensor`; nullptr: the wrench is already in the base frame.
/// Returns (F_b.x, F_b.y, tau_b.z).
Wrench wrenchInBase(const geometry_msgs::Wrench& w, const geometry_msgs::Transform* base_from_sensor);

}  // namespace ros_node
}  // namespace iwander_cbmpc
