// Plain data shared by every part of the core: SI units, doubles, no ROS.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace iwander_cbmpc {

/// Planar pose [x m, y m, theta rad], expressed in the robot frame at the start of the horizon.
using State = Eigen::Vector3d;
/// Body-frame command [vx m/s, vy m/s, omega rad/s].
using Input = Eigen::Vector3d;
/// A point [m] in the start frame (the base frame at the current control step).
using Point2 = Eigen::Vector2d;
/// Wrench [Fx N, Fy N, tau_z N m] acting on the base, in the base frame.
using Wrench = Eigen::Vector3d;

using StateTrajectory = std::vector<State>;
using InputSequence = std::vector<Input>;
using PointList = std::vector<Point2, Eigen::aligned_allocator<Point2>>;

/// What an obstacle point handed to the controller stands for (perception/scan_fusion.h); the
/// controller's face rule beyond a footprint corner depends on it (core/footprint_cbf.h).
enum class PointKind : std::uint8_t {
  kSample = 0,       ///< a measured return: a thinned sample of a surface
  kNearEnd = 1,      ///< a too-close near end: something within a LiDAR's range_min on a beam
  kSideSurface = 2,  ///< a measured return beyond a corner whose surface nearby runs no nearer
                     ///< to the line of the corner's smaller face than the point itself
};
using PointKinds = std::vector<PointKind>;

}  // namespace iwander_cbmpc
