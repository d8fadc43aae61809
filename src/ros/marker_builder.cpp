#include "marker_builder.h"

#include <cmath>
#include <cstdio>

namespace iwander_cbmpc {
namespace ros_node {
namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

}  // namespace

MarkerBuilder::MarkerBuilder(const FootprintSettings& footprint, std::string frame,
                             double lifetime_s)
    : footprint_(footprint), frame_(std::move(frame)), lifetime_(lifetime_s) {}

visualization_msgs::Marker& MarkerBuilder::next(const std::string& ns, int type,
                                                const ros::Time& stamp) {
  if (used_ == array_.markers.size()) array_.markers.emplace_back();
  visualization_msgs::Marker& m = array_.markers[used_];
  m = visualization_msgs::Marker();
  m.header.frame_id = frame_;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = static_cast<int>(used_);  // unique within the array, stable from step to step
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.lifetime = lifetime_;
  m.frame_locked = false;
  ++used_;
  return m;
}

const visualization_msgs::MarkerArray& MarkerBuilder::build(const MarkerInputs& in,
                                                            const ros::Time& stamp) {
  used_ = 0;
  const double a = footprint_.half_length;
  const double b = footprint_.half_width;

  // Faces: 0 front (x = a), 1 back (x = -a), 2 left (y = b), 3 right (y = -b).
  bool active[4] = {false, false, false, false};
  if (in.result != nullptr) {
    for (int face : in.result->active_faces) {
      if (face >= 0 && face < 4) active[face] = true;
    }
  }
  const double ends[4][4] = {{a, -b, a, b}, {-a, -b, -a, b}, {-a, b, a, b}, {-a, -b, a, -b}};
  for (int j = 0; j < 4; ++j) {
    auto& m = next("footprint_faces", visualization_msgs::Marker::LINE_LIST, stamp);
    m.scale.x = active[j] ? 0.04 : 0.02;
    m.color = active[j] ? rgba(0.1f, 0.9f, 0.1f, 1.0f) : rgba(0.3f, 0.6f, 1.0f, 0.9f);
    m.points.push_back(point(ends[j][0], ends[j][1], 0.0));
    m.points.push_back(point(ends[j][2], ends[j][3], 0.0));
  }

  auto& obstacles = next("obstacles", visualization_msgs::Marker::SPHERE_LIST, stamp);
  obstacles.scale.x = obstacles.scale.y = obstacles.scale.z = 0.06;
  obstacles.color = rgba(0.5f, 0.5f, 0.5f, 1.0f);
  if (in.obstacles != nullptr) {
    for (const Point2& p : *in.obstacles) obstacles.points.push_back(point(p.x(), p.y(), 0.0));
  }

  auto& reference = next("reference", visualization_msgs::Marker::SPHERE_LIST, stamp);
  reference.scale.x = reference.scale.y = reference.scale.z = 0.04;
  reference.color = rgba(0.9f, 0.1f, 0.1f, 1.0f);
  auto& predicted = next("predicted", visualization_msgs::Marker::SPHERE_LIST, stamp);
  predicted.scale.x = predicted.scale.y = predicted.scale.z = 0.04;
  predicted.color = rgba(0.1f, 0.8f, 0.1f, 1.0f);
  if (in.result != nullptr) {
    for (const State& x : in.result->reference) reference.points.push_back(point(x.x(), x.y(), 0.01));
    for (const State& x : in.result->predicted) predicted.points.push_back(point(x.x(), x.y(), 0.02));
  }
  // RViz rejects an empty SPHERE_LIST only with a warning; a single point at the origin would
  // lie, so empty lists are made invisible instead.
  for (auto* m : {&obstacles, &reference, &predicted}) {
    if (m->points.empty()) m->color.a = 0.0f;
  }

  auto& force = next("force", visualization_msgs::Marker::ARROW, stamp);
  force.scale.x = 0.03;  // shaft diameter
  force.scale.y = 0.06;  // head diameter
  force.scale.z = 0.08;  // head length
  force.color = rgba(1.0f, 0.6f, 0.0f, 1.0f);
  constexpr double kMetresPerNewton = 0.02;
  force.points.push_back(point(0.0, 0.0, 0.3));
  force.points.push_back(
      point(kMetresPerNewton * in.wrench.x(), kMetresPerNewton * in.wrench.y(), 0.3));

  auto& text = next("status", visualization_msgs::Marker::TEXT_VIEW_FACING, stamp);
  text.scale.z = 0.12;
  text.color = rgba(1.0f, 1.0f, 1.0f, 1.0f);
  text.pose.position.z = 0.8;
  char buffer[256];
  if (in.result != nullptr) {
    std::snprintf(buffer, sizeof buffer, "%s | %s | slack %.1e | clearance %.2f m | cmd %.2f %.2f %.2f",
                  toString(in.decision.action), toString(in.result->outcome), in.result->max_slack,
                  in.result->min_clearance, in.command.x(), in.command.y(), in.command.z());
  } else {
    std::snprintf(buffer, sizeof buffer, "%s | cmd %.2f %.2f %.2f", toString(in.decision.action),
                  in.command.x(), in.command.y(), in.command.z());
  }
  text.text = buffer;

  array_.markers.resize(used_);
  return array_;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
