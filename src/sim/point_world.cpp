#include "iwander_cbmpc/sim/point_world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/kinematics.h"

namespace iwander_cbmpc {
namespace sim {

PointWorld::PointWorld(const FootprintSettings& footprint, double spacing)
    : cbf_(footprint), spacing_(spacing) {}

void PointWorld::addWall(const Point2& a, const Point2& b) {
  const double length = (b - a).norm();
  const int segments = std::max(1, static_cast<int>(std::ceil(length / spacing_ - 1e-9)));
  for (int i = 0; i <= segments; ++i) {
    points_.push_back(a + (b - a) * (static_cast<double>(i) / segments));
  }
}

void PointWorld::addBox(double x_min, double y_min, double x_max, double y_max) {
  addWall(Point2(x_min, y_min), Point2(x_max, y_min));
  addWall(Point2(x_max, y_min), Point2(x_max, y_max));
  addWall(Point2(x_max, y_max), Point2(x_min, y_max));
  addWall(Point2(x_min, y_max), Point2(x_min, y_min));
}

void PointWorld::nearestInBaseFrame(const WorldPose& pose, int count, PointList& out) const {
  order_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Point2 o = FootprintCbf::bodyFramePoint(pose, points_[i]);
    order_.emplace_back(cbf_.clearance(o), static_cast<int>(i));
  }
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(std::max(count, 0)),
                                              order_.size());
  std::partial_sort(order_.begin(), order_.begin() + n, order_.end());
  out.clear();
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(FootprintCbf::bodyFramePoint(pose, points_[order_[i].second]));
  }
}

double PointWorld::clearance(const WorldPose& pose) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Point2& p : points_) {
    best = std::min(best, cbf_.clearance(FootprintCbf::bodyFramePoint(pose, p)));
  }
  return best;
}

WorldPose PointWorld::advance(const WorldPose& pose, const Input& u, double step_s) {
  return propagate(pose, u, step_s);
}

Eigen::Vector2d PointWorld::toBaseFrame(const WorldPose& pose, const Eigen::Vector2d& world) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  return Eigen::Vector2d(c * world.x() + s * world.y(), -s * world.x() + c * world.y());
}

}  // namespace sim
}  // namespace iwander_cbmpc
