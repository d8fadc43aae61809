// A minimal kinematic world for closed-loop runs without ROS: wall segments sampled into
// points (what a thinned LiDAR cloud gives the controller), the walker's pose integrated with
// the model of paper Eq. (2), and the N_obs points nearest to the footprint handed over in the
// base frame. The full simulator (ray-cast LiDARs, user model, collisions) builds on this.
#pragma once

#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {
namespace sim {

/// A pose in the world frame [m, m, rad].
using WorldPose = Eigen::Vector3d;

class PointWorld {
 public:
  /// `spacing` is the distance between the points sampled along each wall [m].
  PointWorld(const FootprintSettings& footprint, double spacing);

  /// Adds the wall from `a` to `b` (world frame), sampled every `spacing` including both ends.
  void addWall(const Point2& a, const Point2& b);
  /// Adds the outline of an axis-aligned box [x_min, x_max] x [y_min, y_max].
  void addBox(double x_min, double y_min, double x_max, double y_max);

  const PointList& points() const { return points_; }

  /// The `count` points nearest to the footprint at `pose`, in the base frame, nearest first.
  void nearestInBaseFrame(const WorldPose& pose, int count, PointList& out) const;

  /// Smallest clearance of the footprint at `pose` to any world point [m] (< 0: penetration).
  double clearance(const WorldPose& pose) const;

  /// One period of the walker under body command u: x += T g(x, u) (paper Eq. (2)).
  static WorldPose advance(const WorldPose& pose, const Input& u, double step_s);

  /// A world-frame force [N] seen in the base frame at `pose`.
  static Eigen::Vector2d toBaseFrame(const WorldPose& pose, const Eigen::Vector2d& world);

 private:
  FootprintCbf cbf_;
  double spacing_;
  PointList points_;
  mutable std::vector<std::pair<double, int>> order_;
};

}  // namespace sim
}  // namespace iwander_cbmpc
