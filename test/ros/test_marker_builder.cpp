// Marker lint: the checks RViz applies before it draws (or silently drops) a marker, on the
// markers of a real CB-MPC step.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/sim/world.h"
#include "marker_builder.h"
#include "world_markers.h"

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
  m.outcome = "solved";
  static PointList obstacles;
  obstacles = in.obstacles;
  m.obstacles = &obstacles;
  return builder.build(m, ros::Time(1234, 500000000));
}

// `expiring`: the controller's markers must vanish when the node stops; the world's are latched
// and stay.
void expectRvizAccepts(const visualization_msgs::MarkerArray& array,
                       const std::string& frame = "base_link", bool expiring = true) {
  ASSERT_FALSE(array.markers.empty());
  std::set<std::pair<std::string, int>> ids;
  for (const Marker& m : array.markers) {
    SCOPED_TRACE(m.ns + "/" + std::to_string(m.id));
    EXPECT_TRUE(ids.insert({m.ns, m.id}).second) << "duplicate (ns, id)";
    EXPECT_EQ(m.header.frame_id, frame);
    EXPECT_EQ(m.action, Marker::ADD);
    if (expiring) {
      EXPECT_GT(m.lifetime.toSec(), 0.0) << "markers must expire when the node stops";
    }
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
      case Marker::LINE_STRIP:
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GE(m.points.size(), 2u) << "a LINE_STRIP needs two points";
        break;
      case Marker::SPHERE_LIST:
        EXPECT_FALSE(m.points.empty());
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GT(m.scale.y, 0.0);
        EXPECT_GT(m.scale.z, 0.0);
        break;
      case Marker::ARROW:
        EXPECT_EQ(m.points.size(), 2u) << "an ARROW from points needs exactly two";
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GT(m.scale.y, 0.0);
        break;
      case Marker::SPHERE:
      case Marker::CYLINDER:
        EXPECT_GT(m.scale.x, 0.0);
        EXPECT_GT(m.scale.y, 0.0);
        EXPECT_GT(m.scale.z, 0.0);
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

TEST(MarkerLint, EveryMarkerPassesRvizChecks) {
  ros::Time::init();
  ros_node::MarkerBuilder builder(CbmpcSettings(), "base_link", 0.5);
  StepResult result;
  {
    SCOPED_TRACE("a plan");
    expectRvizAccepts(buildFromAStep(builder, result));
  }
  SCOPED_TRACE("no plan, no points, a non-finite wrench");
  ros_node::MarkerBuilder empty(CbmpcSettings(), "base_link", 0.5);
  ros_node::MarkerInputs in;
  in.wrench = Wrench(std::nan(""), 1.0, 0.0);
  expectRvizAccepts(empty.build(in, ros::Time(1, 0)));
}

TEST(MarkerLint, ShowsWhatTheStepUsed) {
  ros::Time::init();
  ros_node::MarkerBuilder builder(CbmpcSettings(), "base_link", 0.5);
  StepResult result;
  const auto& array = buildFromAStep(builder, result);
  int faces = 0;
  int ghosts = 0;
  const CbmpcSettings settings;
  for (const Marker& m : array.markers) {
    if (m.ns == "footprint_faces") {
      // The wall 0.25 m ahead holds the front face: h_front = 0.25 on the scale from the floor
      // (0.01) to floor + 1 m / s / gamma (1.01): 24 % of the way, red to yellow. The other
      // faces hold nothing and are grey.
      const bool front = faces == 0;
      const std_msgs::ColorRGBA expected = front ? ros_node::faceColour(0.25, 0.01, 1.01)
                                                 : ros_node::faceColour(0.0, 0.0, 0.0);
      if (front) {
        EXPECT_FLOAT_EQ(m.color.r, expected.r);
        EXPECT_FLOAT_EQ(m.color.g, expected.g);
        EXPECT_GT(m.scale.x, 0.04);
      } else {
        EXPECT_LT(m.scale.x, 0.03) << "face " << faces << " holds nothing";
      }
      ++faces;
    }
    if (m.ns == "ocp_points") {
      EXPECT_EQ(m.points.size(), 11u);
    } else if (m.ns == "reference" || m.ns == "predicted") {
      EXPECT_EQ(m.points.size(), 21u);
    } else if (m.ns == "ghosts") {
      // At 0.5, 1, 1.5 and 2 s: steps 5, 10, 15, 20 of the plan, the footprint's corners there.
      const int k = 5 * (ghosts + 1);
      ++ghosts;
      ASSERT_EQ(m.points.size(), 5u);
      const State& x = result.predicted[static_cast<std::size_t>(k)];
      const double a = settings.footprint.half_length;
      const double b = settings.footprint.half_width;
      EXPECT_NEAR(m.points[0].x, x.x() + std::cos(x.z()) * a - std::sin(x.z()) * b, 1e-12);
      EXPECT_NEAR(m.points[0].y, x.y() + std::sin(x.z()) * a + std::cos(x.z()) * b, 1e-12);
      EXPECT_GT(m.color.a, 0.0f);
    } else if (m.ns == "force") {
      EXPECT_LT(m.points[0].x, -settings.footprint.half_length) << "from behind the back face";
      EXPECT_NEAR(m.points[1].x - m.points[0].x, 0.02 * 30.0, 1e-12);
    } else if (m.ns == "status") {
      EXPECT_NE(m.text.find("normal | solved"), std::string::npos) << m.text;
      EXPECT_NE(m.text.find("m/s"), std::string::npos) << m.text;
      EXPECT_NE(m.text.find("rad/s"), std::string::npos) << m.text;
      EXPECT_NE(m.text.find("nearest point 0.250 m"), std::string::npos) << m.text;
      EXPECT_GT(m.pose.position.y, settings.footprint.half_width) << "beside, not over, the walker";
    }
  }
  EXPECT_EQ(faces, 4);
  EXPECT_EQ(ghosts, 4);
  // Rebuilding reuses the storage and yields the same ids.
  const std::size_t n = array.markers.size();
  EXPECT_EQ(buildFromAStep(builder, result).markers.size(), n);
}

TEST(MarkerLint, SaysNotAvailableBeforeTheFirstPlan) {
  ros::Time::init();
  ros_node::MarkerBuilder builder(CbmpcSettings(), "base_link", 0.5);
  ros_node::MarkerInputs in;
  in.decision.action = SafetyAction::kStop;
  in.decision.reason = "no scan yet";
  in.outcome = "braked";
  const auto& array = builder.build(in, ros::Time(1, 0));
  bool found = false;
  for (const Marker& m : array.markers) {
    if (m.ns == "status") {
      found = true;
      EXPECT_NE(m.text.find("nearest point n/a"), std::string::npos) << m.text;
      EXPECT_NE(m.text.find("no scan yet"), std::string::npos) << m.text;
      EXPECT_EQ(m.text.find("no plan in force"), std::string::npos) << m.text;
    }
    if (m.ns == "ghosts" || m.ns == "predicted" || m.ns == "reference") {
      EXPECT_EQ(m.color.a, 0.0f) << m.ns << ": nothing to show, nothing drawn";
    }
  }
  EXPECT_TRUE(found);
}

TEST(MarkerLint, TheWorldShowsTheTrialsEndAboveB) {
  ros::Time::init();
  sim::WorldFile world;
  world.name = "test";
  world.world.addBox(Point2(2.0, 0.0), 0.3, 0.3, 0.0);
  world.world.addWall(Point2(0.0, 1.0), Point2(4.0, 1.0), 0.1);
  world.world.addCircle(Point2(3.0, -0.8), 0.2);
  world.has_goal = true;
  world.goal = Point2(4.0, 0.0);
  world.route = {Point2(2.0, 0.6), Point2(4.0, 0.0)};
  const auto running = ros_node::worldMarkers(world, "odom", ros::Time(2, 0));
  expectRvizAccepts(running, "odom", false);
  for (const Marker& m : running.markers) EXPECT_NE(m.ns, "outcome") << "not while it runs";
  const auto ended = ros_node::worldMarkers(world, "odom", ros::Time(3, 0), "reached B in 17.8 s",
                                            Point2(4.0, -1.2));
  expectRvizAccepts(ended, "odom", false);
  int texts = 0;
  for (const Marker& m : ended.markers) {
    if (m.ns != "outcome") continue;
    ++texts;
    EXPECT_EQ(m.text, "reached B in 17.8 s");
    EXPECT_DOUBLE_EQ(m.pose.position.x, 4.0);
    EXPECT_DOUBLE_EQ(m.pose.position.y, -1.2);
  }
  EXPECT_EQ(texts, 1);
}

TEST(MarkerLint, TheWorldsGridIsOneOccupancyGridMessageWithMapServersValues) {
  ros::Time::init();
  using sim::CellState;
  // 3 x 2 cells, bottom row first: free, occupied, unknown / unknown, free, occupied.
  const std::vector<CellState> cells{CellState::kFree,    CellState::kOccupied,
                                     CellState::kUnknown, CellState::kUnknown,
                                     CellState::kFree,    CellState::kOccupied};
  const sim::OccupancyGrid grid(3, 2, 0.05, Eigen::Vector3d(1.0, -2.0, 0.5), cells, true);
  const nav_msgs::OccupancyGrid m = ros_node::worldMap(grid, "odom", ros::Time(4, 0));
  EXPECT_EQ(m.header.frame_id, "odom");
  EXPECT_EQ(m.header.stamp, ros::Time(4, 0));
  EXPECT_EQ(m.info.width, 3u);
  EXPECT_EQ(m.info.height, 2u);
  EXPECT_FLOAT_EQ(m.info.resolution, 0.05f);
  EXPECT_DOUBLE_EQ(m.info.origin.position.x, 1.0);
  EXPECT_DOUBLE_EQ(m.info.origin.position.y, -2.0);
  EXPECT_NEAR(2.0 * std::atan2(m.info.origin.orientation.z, m.info.origin.orientation.w), 0.5,
              1e-12);
  const std::vector<std::int8_t> expected{0, 100, -1, -1, 0, 100};
  EXPECT_EQ(m.data, expected);
}

TEST(MarkerLint, TheFaceScaleRunsFromRedAtTheFloorToGreenAtItsTop) {
  const auto c = [](double h) { return ros_node::faceColour(h, 0.01, 1.01); };
  EXPECT_FLOAT_EQ(c(0.0).r, 1.0f);  // below the floor: red
  EXPECT_FLOAT_EQ(c(0.0).g, 0.0f);
  EXPECT_FLOAT_EQ(c(0.01).g, 0.0f);
  EXPECT_FLOAT_EQ(c(0.51).r, 1.0f);  // halfway: yellow
  EXPECT_FLOAT_EQ(c(0.51).g, 1.0f);
  EXPECT_FLOAT_EQ(c(1.01).r, 0.0f);  // at the top and beyond: green
  EXPECT_FLOAT_EQ(c(5.0).g, 1.0f);
  EXPECT_FLOAT_EQ(c(0.26).g, 0.5f);
  EXPECT_FLOAT_EQ(c(0.76).r, 0.5f);
}

}  // namespace
