#include "marker_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "iwander_cbmpc/core/footprint_cbf.h"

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

constexpr double kGhostSpacingS = 0.5;  // a ghost of the footprint every half second [s]
constexpr int kGhostCount = 4;          // 0.5 .. 2 s: the paper's horizon
constexpr double kMetresPerNewton = 0.02;

}  // namespace

std_msgs::ColorRGBA faceColour(double h, double floor, double top) {
  // Linear in h from the floor to the top: red -> yellow -> green.
  const double span = top - floor;
  const double f = span > 0.0 ? std::clamp((h - floor) / span, 0.0, 1.0) : (h > floor ? 1.0 : 0.0);
  const float red = f < 0.5 ? 1.0f : static_cast<float>(2.0 * (1.0 - f));
  const float green = f < 0.5 ? static_cast<float>(2.0 * f) : 1.0f;
  return rgba(red, green, 0.0f, 1.0f);
}

std::array<double, 4> heldFaceValues(const FootprintSettings& footprint, const StepResult* result,
                                     const PointList* obstacles) {
  std::array<double, 4> held;
  held.fill(std::numeric_limits<double>::infinity());
  if (obstacles == nullptr) return held;
  const FootprintCbf cbf(footprint);
  const std::size_t n = obstacles->size();
  const bool planned = result != nullptr && result->active_faces.size() >= n &&
                       static_cast<std::size_t>(result->point_count) == n;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& p = (*obstacles)[i];
    const int face = planned ? result->active_faces[i] : cbf.activeFace(p);
    if (face < 0 || face >= 4) continue;
    held[static_cast<std::size_t>(face)] =
        std::min(held[static_cast<std::size_t>(face)], cbf.faceValues(p)[static_cast<std::size_t>(face)]);
  }
  return held;
}

MarkerBuilder::MarkerBuilder(const CbmpcSettings& settings, std::string frame, double lifetime_s)
    : footprint_(settings.footprint),
      floor_(settings.ocp.safety_margin),
      scale_top_(settings.ocp.safety_margin +
                 settings.ocp.input_limit.x() / std::max(settings.ocp.cbf_rate, 1e-9)),
      step_s_(settings.ocp.step_s),
      frame_(std::move(frame)),
      lifetime_(lifetime_s) {}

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
  const std::array<double, 4> held = heldFaceValues(footprint_, in.result, in.obstacles);
  const double ends[4][4] = {{a, -b, a, b}, {-a, -b, -a, b}, {-a, b, a, b}, {-a, -b, a, -b}};
  for (int j = 0; j < 4; ++j) {
    auto& m = next("footprint_faces", visualization_msgs::Marker::LINE_LIST, stamp);
    const double h = held[static_cast<std::size_t>(j)];
    const bool holds = std::isfinite(h);
    m.scale.x = holds ? 0.05 : 0.02;
    m.color = holds ? faceColour(h, floor_, scale_top_) : rgba(0.55f, 0.6f, 0.7f, 0.9f);
    m.points.push_back(point(ends[j][0], ends[j][1], 0.0));
    m.points.push_back(point(ends[j][2], ends[j][3], 0.0));
  }

  auto& obstacles = next("ocp_points", visualization_msgs::Marker::SPHERE_LIST, stamp);
  obstacles.scale.x = obstacles.scale.y = obstacles.scale.z = 0.07;
  obstacles.color = rgba(1.0f, 0.2f, 1.0f, 1.0f);
  if (in.obstacles != nullptr) {
    for (const Point2& p : *in.obstacles) obstacles.points.push_back(point(p.x(), p.y(), 0.03));
  }

  auto& reference = next("reference", visualization_msgs::Marker::LINE_STRIP, stamp);
  reference.scale.x = 0.025;
  reference.color = rgba(1.0f, 0.55f, 0.0f, 1.0f);
  auto& predicted = next("predicted", visualization_msgs::Marker::LINE_STRIP, stamp);
  predicted.scale.x = 0.035;
  predicted.color = rgba(0.0f, 0.9f, 1.0f, 1.0f);
  const StepResult* plan = in.result;
  if (plan != nullptr) {
    planned_ = true;
    for (const State& x : plan->reference) reference.points.push_back(point(x.x(), x.y(), 0.01));
    for (const State& x : plan->predicted) predicted.points.push_back(point(x.x(), x.y(), 0.02));
  }
  // An empty or one-point strip is invalid: RViz warns and drops it. Without a plan the strips
  // get two coincident points and no colour instead.
  for (auto* m : {&reference, &predicted}) {
    if (m->points.size() < 2) {
      m->points.assign(2, point(0.0, 0.0, 0.0));
      m->color.a = 0.0f;
    }
  }
  if (obstacles.points.empty()) {
    obstacles.points.push_back(point(0.0, 0.0, 0.0));
    obstacles.color.a = 0.0f;
  }

  // Ghosts of the footprint along the plan: where the walker will be in 0.5, 1, 1.5 and 2 s.
  const double corners[5][2] = {{a, b}, {-a, b}, {-a, -b}, {a, -b}, {a, b}};
  for (int g = 1; g <= kGhostCount; ++g) {
    auto& ghost = next("ghosts", visualization_msgs::Marker::LINE_STRIP, stamp);
    ghost.scale.x = 0.015;
    ghost.color = rgba(0.0f, 0.9f, 1.0f, static_cast<float>(0.75 - 0.15 * (g - 1)));
    const int steps = plan != nullptr ? static_cast<int>(plan->predicted.size()) - 1 : 0;
    const int k = static_cast<int>(std::lround(g * kGhostSpacingS / step_s_));
    if (plan == nullptr || k < 1 || k > steps) {
      ghost.points.assign(2, point(0.0, 0.0, 0.0));
      ghost.color.a = 0.0f;
      continue;
    }
    const State& x = plan->predicted[static_cast<std::size_t>(k)];
    const double c = std::cos(x.z());
    const double s = std::sin(x.z());
    for (const auto& corner : corners) {
      ghost.points.push_back(point(x.x() + c * corner[0] - s * corner[1],
                                   x.y() + s * corner[0] + c * corner[1], 0.0));
    }
  }

  // The user's force, drawn from behind the back face: beside the paths, not over them.
  auto& force = next("force", visualization_msgs::Marker::ARROW, stamp);
  force.scale.x = 0.03;  // shaft diameter
  force.scale.y = 0.06;  // head diameter
  force.scale.z = 0.08;  // head length
  force.color = rgba(0.25f, 0.45f, 1.0f, 1.0f);
  const double fx = std::isfinite(in.wrench.x()) ? in.wrench.x() : 0.0;
  const double fy = std::isfinite(in.wrench.y()) ? in.wrench.y() : 0.0;
  force.points.push_back(point(-a - 0.1, 0.0, 0.3));
  force.points.push_back(point(-a - 0.1 + kMetresPerNewton * fx, kMetresPerNewton * fy, 0.3));
  if (force.points[0] == force.points[1]) force.color.a = 0.0f;

  auto& text = next("status", visualization_msgs::Marker::TEXT_VIEW_FACING, stamp);
  text.scale.z = 0.11;
  text.color = rgba(1.0f, 1.0f, 1.0f, 1.0f);
  text.pose.position.x = 0.0;
  text.pose.position.y = b + 0.75;  // beside the left face, clear of the footprint and paths
  text.pose.position.z = 0.5;
  char buffer[320];
  const double speed = std::hypot(in.command.x(), in.command.y());
  if (plan != nullptr) {
    std::snprintf(buffer, sizeof buffer,
                  "%s | %s\ncommand %.2f m/s, yaw rate %.2f rad/s\nnearest point %.3f m | slack "
                  "%.1e",
                  toString(in.decision.action), in.outcome, speed, in.command.z(),
                  plan->min_clearance, plan->max_slack);
  } else {
    std::snprintf(buffer, sizeof buffer,
                  "%s | %s\ncommand %.2f m/s, yaw rate %.2f rad/s\nnearest point n/a | slack "
                  "n/a%s",
                  toString(in.decision.action), in.outcome, speed, in.command.z(),
                  planned_ ? " (no plan in force)" : "");
  }
  text.text = buffer;
  if (!in.decision.reason.empty() && in.decision.action != SafetyAction::kNormal) {
    text.text += "\n" + in.decision.reason;
  }

  array_.markers.resize(used_);
  return array_;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
