// Marker lint: the checks RViz applies before it draws (or silently drops) a marker, on the
// markers of a real CB-MPC step.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "marker_builder.h"

namespace {

using namespace iwander_cbmpc;
using visualization_msgs::Marker;

const visualization_msgs::MarkerArray& buildFromAStep(ros_node::MarkerBuilder& builder,
                                                      StepResult& keep) {
  // Timing belongs to the benchmarks: under a sanitizer the 50 ms budget would turn this
  // solve into a braking fallback, and the markers would show that instead.
  CbmpcSettings settings;
  settings.solver.max_solve_time_s = 2.0;
  CbmpcController c{settings};
  StepInput in;
  in.wrench = Wrench(30.0, 0.0, 2.0);
  for (double y = -0.5; y <= 0.5; y += 0.1) in.obstacles.emplace_back(0.7, y);
  keep = c.step(in);
  ros_node::MarkerInputs m;
  m.result = &keep;
  m.wrench = in.wrench;
  m.command = keep.command;
  m.decision.action = SafetyAction::kNormal;
  static PointList obstacles;
  obstacles = in.obstacles;
  m.obstacles = &obstacles;
  return builder.build(m, ros::Time(1234, 500000000));
}

TEST(MarkerLint, EveryMarkerPassesRvizChecks) {
  ros::Time::init();
  ros_node::MarkerBuilder builder(FootprintSettings(), "base_link", 0.5);
  StepResult result;
  const auto& array = buildFromAStep(builder, result);
  ASSERT_FALSE(array.markers.empty());
  std::set<std::pair<std::string, int>> ids;
  for (const Marker& m : array.markers) {
    SCOPED_TRACE(m.ns + "/" + std::to_string(m.id));
    EXPECT_TRUE(ids.insert({m.ns, m.id}).second) << "duplicate (ns, id)";
    EXPECT_EQ(m.header.frame_id, "base_link");
    EXPECT_EQ(m.action, Marker::ADD);
    EXPECT_GT(m.lifetime.toSec(), 0.0) << "markers must expire when the node stops";
    const auto& q = m.pose.orientation;
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-9) << "quaternion";
    for (double v : {m.pose.position.x, m.pose.position.y, m.pose.position.z}) {
      EXPECT_TRUE(std::isfinite(v));
    }
    for (float c : {m.color.r, m.color.g, m.color.b, m.color.a}) {
      EXPECT_GE(c, 0.0f);
      EXPECT_LE(c, 1.0f);
    }
    for (const auto& p : m.points) {
      EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    }
    switch (m.type) {
      case Marker::LINE_LIST:
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_EQ(m.points.size() % 2, 0u) << "LINE_LIST needs pairs";
        EXPECT_FALSE(m.points.empty());
        break;
      case Marker::SPHERE_LIST:
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GT(m.scale.y, 0.0);
        EXPECT_GT(m.scale.z, 0.0);
        break;
      case Marker::ARROW:
        EXPECT_EQ(m.points.size(), 2u) << "an ARROW from points needs exactly two";
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GT(m.scale.y, 0.0);
        break;
      case Marker::TEXT_VIEW_FACING:
        EXPECT_GT(m.scale.z, 0.0);
        EXPECT_FALSE(m.text.empty());
        break;
      default:
        ADD_FAILURE() << "unexpected marker type " << m.type;
    }
  }
}

TEST(MarkerLint, ShowsWhatTheStepUsed) {
  ros::Time::init();
  ros_node::MarkerBuilder builder(FootprintSettings(), "base_link", 0.5);
  StepResult result;
  const auto& array = buildFromAStep(builder, result);
  int faces = 0;
  int green_faces = 0;
  for (const Marker& m : array.markers) {
    if (m.ns == "footprint_faces") {
      ++faces;
      if (m.color.g > 0.8f && m.color.r < 0.2f) ++green_faces;
    }
    if (m.ns == "obstacles") {
      EXPECT_EQ(m.points.size(), 11u);
    } else if (m.ns == "reference" || m.ns == "predicted") {
      EXPECT_EQ(m.points.size(), 21u);
    } else if (m.ns == "status") {
      EXPECT_NE(m.text.find("solved"), std::string::npos);
    }
  }
  EXPECT_EQ(faces, 4);
  EXPECT_GE(green_faces, 1) << "the wall ahead makes the front face active";
  // Rebuilding reuses the storage and yields the same ids.
  const std::size_t n = array.markers.size();
  EXPECT_EQ(buildFromAStep(builder, result).markers.size(), n);
}

}  // namespace
