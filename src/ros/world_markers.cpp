#include "world_markers.h"

#include <geometry_msgs/Point.h>

#include <cmath>

namespace iwander_cbmpc {
namespace ros_node {
namespace {

constexpr double kObstacleHeight = 0.5;  // drawn height of circles [m]; the sim is planar

geometry_msgs::Point point(const Point2& p, double z = 0.0) {
  geometry_msgs::Point m;
  m.x = p.x();
  m.y = p.y();
  m.z = z;
  return m;
}

visualization_msgs::Marker base(const std::string& frame, const ros::Time& stamp,
                                const std::string& ns, int id, int type) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.a = 1.0;
  m.frame_locked = false;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray worldMarkers(const sim::WorldFile& world, const std::string& frame,
                                             const ros::Time& stamp, const std::string& outcome,
                                             const Point2& outcome_at) {
  visualization_msgs::MarkerArray out;
  int id = 0;
  for (const sim::Obstacle& o : world.world.obstacles()) {
    if (o.type == sim::ObstacleType::kCircle) {
      auto m = base(frame, stamp, "obstacles", id++, visualization_msgs::Marker::CYLINDER);
      m.pose.position = point(o.center, 0.5 * kObstacleHeight);
      m.scale.x = m.scale.y = 2.0 * o.radius;
      m.scale.z = kObstacleHeight;
      m.color.r = m.color.g = m.color.b = 0.8f;
      out.markers.push_back(m);
      continue;
    }
    auto m = base(frame, stamp, "obstacles", id++, visualization_msgs::Marker::LINE_STRIP);
    m.scale.x = 0.03;  // line width [m]
    // Light grey: visible on RViz's dark background, and no colour the controller's markers use.
    m.color.r = m.color.g = m.color.b = 0.8f;
    for (const Point2& p : o.outline) m.points.push_back(point(p));
    if (o.closed && !o.outline.empty()) m.points.push_back(point(o.outline.front()));
    out.markers.push_back(m);
  }
  if (world.has_goal) {
    auto m = base(frame, stamp, "goal", 0, visualization_msgs::Marker::SPHERE);
    m.pose.position = point(world.goal, 0.05);
    m.scale.x = m.scale.y = m.scale.z = 0.2;
    m.color.r = 0.1f;
    m.color.g = 0.4f;
    m.color.b = 0.9f;
    out.markers.push_back(m);
  }
  if (!world.route.empty()) {
    auto m = base(frame, stamp, "route", 0, visualization_msgs::Marker::LINE_LIST);
    m.scale.x = 0.015;
    m.color.r = 0.1f;
    m.color.g = 0.4f;
    m.color.b = 0.9f;
    m.color.a = 0.6f;
    Point2 from = world.start.head<2>();
    for (const Point2& to : world.route) {
      // Dashes of 0.1 m every 0.2 m.
      const double length = (to - from).norm();
      for (double s = 0.0; s < length; s += 0.2) {
        m.points.push_back(point(from + (to - from) * (s / length)));
        m.points.push_back(point(from + (to - from) * (std::min(s + 0.1, length) / length)));
      }
      from = to;
    }
    if (!m.points.empty()) out.markers.push_back(m);
  }
  if (!outcome.empty()) {
    auto m = base(frame, stamp, "outcome", 0, visualization_msgs::Marker::TEXT_VIEW_FACING);
    m.pose.position = point(outcome_at, 0.8);
    m.scale.z = 0.2;
    m.color.r = 0.3f;
    m.color.g = 1.0f;
    m.color.b = 0.3f;
    m.text = outcome;
    out.markers.push_back(m);
  }
  return out;
}

nav_msgs::OccupancyGrid worldMap(const sim::OccupancyGrid& grid, const std::string& frame,
                                 const ros::Time& stamp) {
  nav_msgs::OccupancyGrid m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(grid.resolution());
  m.info.width = static_cast<std::uint32_t>(grid.width());
  m.info.height = static_cast<std::uint32_t>(grid.height());
  m.info.origin.position.x = grid.origin().x();
  m.info.origin.position.y = grid.origin().y();
  m.info.origin.orientation.z = std::sin(0.5 * grid.origin().z());
  m.info.origin.orientation.w = std::cos(0.5 * grid.origin().z());
  m.data.resize(grid.cells().size());
  // Both are row-major from the bottom row; CellState holds the message's values.
  for (std::size_t i = 0; i < grid.cells().size(); ++i) {
    m.data[i] = static_cast<std::int8_t>(grid.cells()[i]);
  }
  return m;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
