// Hand-computed checks of the obstacle world: ray casts against every shape, exact footprint
// collisions at corners and edges, clearances, and the world-file loader.
// The footprint is the paper's: a = 0.45 m, b = 0.40 m.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "iwander_cbmpc/sim/world.h"

using iwander_cbmpc::FootprintSettings;
using iwander_cbmpc::Point2;
using iwander_cbmpc::sim::World;
using iwander_cbmpc::sim::WorldFile;
using iwander_cbmpc::sim::WorldFileError;
using iwander_cbmpc::sim::WorldPose;
using Vec2 = Eigen::Vector2d;

namespace {

const double kPi = std::acos(-1.0);
const double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-12;
const FootprintSettings kFootprint;  // 0.45 x 0.40

// A concave "C" opening toward -x: outer square [1, 3] x [-1, 1], notch [1, 2] x [-0.5, 0.5].
World notchWorld() {
  World w;
  w.addPolygon({Point2(1, -1), Point2(3, -1), Point2(3, 1), Point2(1, 1), Point2(1, 0.5),
                Point2(2, 0.5), Point2(2, -0.5), Point2(1, -0.5)});
  return w;
}

std::string errorOf(const std::string& yaml) {
  try {
    iwander_cbmpc::sim::parseWorldFile(yaml, "test.yaml");
  } catch (const WorldFileError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "name: t\nstart: [0, 0, 0]\n";

}  // namespace

// ---- ray casts --------------------------------------------------------------------------------

TEST(WorldRayCast, CircleAheadBehindAndOffset) {
  World w;
  w.addCircle(Point2(3.0, 0.0), 0.5);
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 2.5, kTol);
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(7, 0)), 2.5, kTol);  // direction need not be unit
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(-1, 0)), kInf);        // behind the origin
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(0, 1)), kInf);         // sideways
  // Chord at height 0.3: the surface is at x = 3 - sqrt(0.25 - 0.09) = 2.6.
  EXPECT_NEAR(w.rayCast(Point2(0, 0.3), Vec2(1, 0)), 2.6, kTol);
  EXPECT_EQ(w.rayCast(Point2(0, 0.6), Vec2(1, 0)), kInf);  // passes 0.1 m above
}

TEST(WorldRayCast, CircleTangentAndFromInside) {
  World w;
  w.addCircle(Point2(2.0, 1.0), 1.0);
  // The x axis touches the circle at (2, 0): a grazing ray hits there.
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 2.0, 1e-9);
  EXPECT_EQ(w.rayCast(Point2(0, -1e-6), Vec2(1, 0)), kInf);
  // Inside (and on) the solid circle the first material is at 0.
  EXPECT_EQ(w.rayCast(Point2(2.0, 1.5), Vec2(1, 0)), 0.0);
  EXPECT_EQ(w.rayCast(Point2(2.0, 0.0), Vec2(0, -1)), 0.0);
}

TEST(WorldRayCast, MaxRangeCutsOff) {
  World w;
  w.addCircle(Point2(3.0, 0.0), 0.5);
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(1, 0), 2.4), kInf);
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0), 2.5), 2.5, kTol);
}

TEST(WorldRayCast, AxisAlignedBoxFacesInsideAndEdge) {
  World w;
  w.addBox(Point2(2.0, 0.0), 1.0, 2.0);  // [1.5, 2.5] x [-1, 1]
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 1.5, kTol);
  EXPECT_NEAR(w.rayCast(Point2(2, 3), Vec2(0, -1)), 2.0, kTol);  // top face y = 1
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0.5)), std::hypot(1.5, 0.75), kTol);  // (1.5, 0.75)
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(1, 1)), kInf);  // passes over the corner (1.5, 1)
  EXPECT_EQ(w.rayCast(Point2(2, 0.5), Vec2(1, 0)), 0.0);  // from inside
  // A ray along the face y = 1 (collinear with an edge) hits its near end.
  EXPECT_NEAR(w.rayCast(Point2(0, 1), Vec2(1, 0)), 1.5, kTol);
  EXPECT_EQ(w.rayCast(Point2(0, 1.0 + 1e-6), Vec2(1, 0)), kInf);
}

TEST(WorldRayCast, RotatedBoxCorner) {
  World w;
  w.addBox(Point2(3.0, 0.0), 1.0, 1.0, kPi / 4.0);  // a diamond, corner at x = 3 - sqrt(2)/2
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 3.0 - std::sqrt(0.5), 1e-12);
  // From (3, -2) straight up: the lower corner at y = -sqrt(2)/2.
  EXPECT_NEAR(w.rayCast(Point2(3, -2), Vec2(0, 1)), 2.0 - std::sqrt(0.5), 1e-12);
}

TEST(WorldRayCast, ConcavePolygonNotch) {
  const World w = notchWorld();
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 2.0, kTol);    // into the notch, its bottom
  EXPECT_NEAR(w.rayCast(Point2(0, 0.75), Vec2(1, 0)), 1.0, kTol); // the arm
  EXPECT_NEAR(w.rayCast(Point2(1.5, 0), Vec2(0, 1)), 0.5, kTol);  // inside the notch: free
  EXPECT_EQ(w.rayCast(Point2(2.5, 0), Vec2(0, 1)), 0.0);           // inside the material
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(-1, 0)), kInf);
}

TEST(WorldRayCast, ThinWallHitsEndsAndMisses) {
  World w;
  w.addWall(Point2(1, -1), Point2(1, 1));
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 1.0, kTol);
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 1)), std::sqrt(2.0), 1e-12);  // its end (1, 1)
  EXPECT_EQ(w.rayCast(Point2(0, 0), Vec2(1, 1.01)), kInf);
  EXPECT_EQ(w.rayCast(Point2(2, 0), Vec2(1, 0)), kInf);  // behind
  EXPECT_NEAR(w.rayCast(Point2(2, 0), Vec2(-1, 0)), 1.0, kTol);  // seen from both sides
  EXPECT_EQ(w.rayCast(Point2(1, 0), Vec2(1, 0)), 0.0);   // starting on it
}

TEST(WorldRayCast, NearestOfSeveralAndThickWall) {
  World w;
  w.addWall(Point2(4, -1), Point2(4, 1), 0.2);  // thick: material x in [3.9, 4.1]
  w.addCircle(Point2(6, 0), 0.5);
  EXPECT_NEAR(w.rayCast(Point2(0, 0), Vec2(1, 0)), 3.9, kTol);
  EXPECT_NEAR(w.rayCast(Point2(10, 0), Vec2(-1, 0)), 3.5, kTol);
}

// ---- collisions and clearance -----------------------------------------------------------------

TEST(WorldCollision, EmptyWorldIsFree) {
  World w;
  int nearest = 7;
  EXPECT_FALSE(w.collides(WorldPose::Zero(), kFootprint));
  EXPECT_EQ(w.clearance(WorldPose::Zero(), kFootprint, &nearest), kInf);
  EXPECT_EQ(nearest, -1);
}

TEST(WorldCollision, CornerTouchingACircle) {
  // A 0.2 m circle on the diagonal beyond the front-left corner (0.45, 0.40).
  const Vec2 diag(std::sqrt(0.5), std::sqrt(0.5));
  World touching;
  touching.addCircle(Point2(0.45, 0.40) + 0.2 * diag, 0.2);
  EXPECT_TRUE(touching.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(touching.clearance(WorldPose::Zero(), kFootprint), 0.0, 1e-12);
  World near;
  near.addCircle(Point2(0.45, 0.40) + (0.2 + 1e-6) * diag, 0.2);
  EXPECT_FALSE(near.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(near.clearance(WorldPose::Zero(), kFootprint), 1e-6, 1e-12);
  // The same circle is beside the face, not the corner, when the walker moves 0.3 m along y:
  // centre (0.591, 0.541) vs face x = 0.45 -> 0.1414 - 0.2 < 0: overlap.
  EXPECT_TRUE(near.collides(WorldPose(0.0, 0.3, 0.0), kFootprint));
}

TEST(WorldCollision, EdgeTouchingAWall) {
  World touching;
  touching.addWall(Point2(0.45, -1), Point2(0.45, 1));  // on the front face
  EXPECT_TRUE(touching.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(touching.clearance(WorldPose::Zero(), kFootprint), 0.0, kTol);
  World apart;
  apart.addWall(Point2(0.46, -1), Point2(0.46, 1));
  EXPECT_FALSE(apart.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(apart.clearance(WorldPose::Zero(), kFootprint), 0.01, kTol);
  // A wall beside the face (past the corner's y) is 0.1 m away diagonally-free: its end
  // (0.45, 0.5) is 0.1 m from the corner (0.45, 0.40).
  World beside;
  beside.addWall(Point2(0.45, 0.5), Point2(0.45, 2));
  EXPECT_NEAR(beside.clearance(WorldPose::Zero(), kFootprint), 0.1, kTol);
  EXPECT_FALSE(beside.collides(WorldPose::Zero(), kFootprint));
}

TEST(WorldCollision, WallCrossingTheFootprintWithoutEnds) {
  // A line through the whole footprint: no end inside, still a collision; its deepest point
  // (0, 0) is 0.40 m from the nearest face.
  World w;
  w.addWall(Point2(-5, 0), Point2(5, 0));
  EXPECT_TRUE(w.collides(WorldPose(1.0, 0.0, 0.3), kFootprint));
  EXPECT_NEAR(w.clearance(WorldPose::Zero(), kFootprint), -0.40, kTol);
}

TEST(WorldCollision, RotatedFootprintAgainstAWall) {
  // At theta = 45 deg the footprint reaches x = (a + b) / sqrt(2) = 0.601041 m.
  const double reach = 0.85 / std::sqrt(2.0);
  const WorldPose pose(0.0, 0.0, kPi / 4.0);
  World apart;
  apart.addWall(Point2(0.62, -2), Point2(0.62, 2));
  EXPECT_FALSE(apart.collides(pose, kFootprint));
  EXPECT_NEAR(apart.clearance(pose, kFootprint), 0.62 - reach, 1e-12);
  // Unrotated, the same wall is 0.17 m from the front face.
  EXPECT_NEAR(apart.clearance(WorldPose::Zero(), kFootprint), 0.17, kTol);
  // A box face at x = 0.60: the corner is inside the box by reach - 0.60.
  World box;
  box.addBox(Point2(1.1, 0.0), 1.0, 4.0);  // x in [0.6, 1.6]
  EXPECT_TRUE(box.collides(pose, kFootprint));
  EXPECT_NEAR(box.clearance(pose, kFootprint), -(reach - 0.60), 1e-12);
  EXPECT_FALSE(box.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(box.clearance(WorldPose::Zero(), kFootprint), 0.15, kTol);
}

TEST(WorldCollision, ClearanceOfCirclesByHand) {
  World ahead;
  ahead.addCircle(Point2(2.0, 0.0), 0.5);
  EXPECT_NEAR(ahead.clearance(WorldPose::Zero(), kFootprint), 2.0 - 0.45 - 0.5, kTol);
  World diagonal;  // 0.3, 0.4 beyond the corner: 0.5 m from it
  diagonal.addCircle(Point2(0.75, 0.80), 0.1);
  EXPECT_NEAR(diagonal.clearance(WorldPose::Zero(), kFootprint), 0.4, kTol);
  World inside;  // centre 0.15 m inside the front face
  inside.addCircle(Point2(0.3, 0.0), 0.1);
  EXPECT_TRUE(inside.collides(WorldPose::Zero(), kFootprint));
  EXPECT_NEAR(inside.clearance(WorldPose::Zero(), kFootprint), -0.25, kTol);
  // Seen from a pose turned by pi/2 at (0, -2): the circle at (2, 0)... now at body (2, -2).
  EXPECT_NEAR(ahead.clearance(WorldPose(0.0, -2.0, kPi / 2.0), kFootprint),
              std::hypot(2.0 - 0.45, 2.0 - 0.40) - 0.5, 1e-12);
}

TEST(WorldCollision, OverlappingBoxDepthAndNearestIndex) {
  World w;
  w.addCircle(Point2(5.0, 5.0), 0.1);
  w.addBox(Point2(0.5, 0.0), 0.2, 0.2);  // x in [0.4, 0.6]: 0.05 m into the front face
  int nearest = -1;
  EXPECT_NEAR(w.clearance(WorldPose::Zero(), kFootprint, &nearest), -0.05, kTol);
  EXPECT_EQ(nearest, 1);
  // An obstacle entirely inside the footprint is a collision too.
  World small;
  small.addBox(Point2(0.0, 0.0), 0.1, 0.1);
  EXPECT_TRUE(small.collides(WorldPose::Zero(), kFootprint));
  // A polygon enclosing the footprint: the corners are 0.05 m inside its outline.
  World around;
  around.addBox(Point2(0.0, 0.0), 1.0, 0.9);
  EXPECT_NEAR(around.clearance(WorldPose::Zero(), kFootprint), -0.05, kTol);
}

TEST(WorldCollision, FootprintFitsTheConcaveNotch) {
  const World w = notchWorld();
  // x in [1.05, 1.95], y in [-0.4, 0.4] inside the notch (1, 2) x (-0.5, 0.5).
  EXPECT_FALSE(w.collides(WorldPose(1.5, 0.0, 0.0), kFootprint));
  EXPECT_NEAR(w.clearance(WorldPose(1.5, 0.0, 0.0), kFootprint), 0.05, kTol);
  // Turned by pi/2: y in [-0.45, 0.45], x in [1.1, 1.9].
  EXPECT_NEAR(w.clearance(WorldPose(1.5, 0.0, kPi / 2.0), kFootprint), 0.05, 1e-12);
  // 0.1 m deeper the front face is 0.05 m into the notch bottom.
  EXPECT_TRUE(w.collides(WorldPose(1.6, 0.0, 0.0), kFootprint));
  EXPECT_NEAR(w.clearance(WorldPose(1.6, 0.0, 0.0), kFootprint), -0.05, kTol);
}

TEST(WorldCollision, InvalidShapesAreRejected) {
  World w;
  EXPECT_THROW(w.addCircle(Point2(0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(w.addBox(Point2(0, 0), -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(w.addPolygon({Point2(0, 0), Point2(1, 0)}), std::invalid_argument);
  EXPECT_THROW(w.addPolygon({Point2(0, 0), Point2(1, 0), Point2(2, 0)}), std::invalid_argument);
  EXPECT_THROW(w.addPolygon({Point2(0, 0), Point2(1, 1), Point2(1, 0), Point2(0, 1)}),
               std::invalid_argument);  // a bow tie
  EXPECT_THROW(w.addWall(Point2(1, 1), Point2(1, 1)), std::invalid_argument);
  EXPECT_THROW(w.rayCast(Point2(0, 0), Vec2(0, 0)), std::invalid_argument);
  EXPECT_TRUE(w.obstacles().empty());
}

// ---- world files ------------------------------------------------------------------------------

TEST(WorldFileLoad, EveryShape) {
  const WorldFile f = iwander_cbmpc::sim::parseWorldFile(
      "name: shapes\n"
      "start: [1.0, 2.0, 0.5]\n"
      "goal: [5.0, -1.0]\n"
      "obstacles:\n"
      "  - {type: box, center: [2.5, 0.0], size: [0.4, 1.0], yaw: 0.0}\n"
      "  - {type: circle, center: [1.0, 1.0], radius: 0.2}\n"
      "  - {type: polygon, points: [[0,0],[1,0],[1,1]]}\n"
      "  - {type: wall, from: [0, -0.65], to: [12, -0.65]}\n"
      "  - {type: wall, from: [0, 3], to: [1, 3], thickness: 0.1}\n"
      "  - {type: box, center: [9, 9], size: [1, 1]}\n",
      "inline");
  EXPECT_EQ(f.name, "shapes");
  EXPECT_EQ(f.start, WorldPose(1.0, 2.0, 0.5));
  ASSERT_TRUE(f.has_goal);
  EXPECT_EQ(f.goal, Point2(5.0, -1.0));
  ASSERT_EQ(f.world.obstacles().size(), 6u);
  // Each shape is where the file says: probe each with a ray by hand.
  EXPECT_NEAR(f.world.rayCast(Point2(2.5, 5), Vec2(0, -1)), 4.5, kTol);   // box y = 0.5
  EXPECT_NEAR(f.world.rayCast(Point2(1.0, 1.5), Vec2(0, -1)), 0.3, kTol); // circle top 1.2
  EXPECT_NEAR(f.world.rayCast(Point2(0.5, -0.5), Vec2(0, 1)), 0.5, kTol); // polygon y = 0
  EXPECT_NEAR(f.world.rayCast(Point2(7, 0), Vec2(0, -1)), 0.65, kTol);    // wall
  EXPECT_NEAR(f.world.rayCast(Point2(0.5, 4), Vec2(0, -1)), 0.95, kTol);  // thick wall 3.05
  EXPECT_NEAR(f.world.rayCast(Point2(9, 5), Vec2(0, 1)), 3.5, kTol);      // yaw defaults to 0
}

TEST(WorldFileLoad, NoGoalNoObstacles) {
  const WorldFile f = iwander_cbmpc::sim::parseWorldFile(kHeader, "inline");
  EXPECT_FALSE(f.has_goal);
  EXPECT_TRUE(f.world.obstacles().empty());
}

TEST(WorldFileLoad, MalformedFilesNameTheEntry) {
  const std::string two = kHeader + "obstacles:\n  - {type: circle, center: [0, 5], radius: 1}\n";
  auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  std::string m = errorOf(two + "  - {type: circle, center: [1, 1]}\n");
  EXPECT_TRUE(has(m, "test.yaml") && has(m, "obstacles[1] (circle)") && has(m, "radius")) << m;
  m = errorOf(two + "  - {type: circle, center: [1, 1], raduis: 0.2}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (circle)") && has(m, "unknown key 'raduis'")) << m;
  m = errorOf(two + "  - {type: circle, center: [1, 1], radius: -0.2}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (circle)") && has(m, "radius > 0")) << m;
  m = errorOf(two + "  - {type: triangle, points: [[0,0],[1,0],[1,1]]}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (triangle)") && has(m, "unknown type")) << m;
  m = errorOf(two + "  - {type: box, center: [1, 1, 0], size: [1, 1]}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (box).center") && has(m, "2 numbers")) << m;
  m = errorOf(two + "  - {type: box, center: [1, 1], size: [1, abc]}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (box).size") && has(m, "'abc'")) << m;
  m = errorOf(two + "  - {type: polygon, points: [[0,0],[1,0]]}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (polygon)") && has(m, "at least 3")) << m;
  m = errorOf(two + "  - {type: wall, from: [1, 1], to: [1, 1]}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (wall)") && has(m, "coincide")) << m;
  m = errorOf(two + "  - {center: [1, 1]}\n");
  EXPECT_TRUE(has(m, "obstacles[1]") && has(m, "'type'")) << m;
  m = errorOf(two + "  - {type: circle, center: [.nan, 1], radius: 1}\n");
  EXPECT_TRUE(has(m, "obstacles[1] (circle).center") && has(m, "finite")) << m;
  m = errorOf("name: t\nstart: [0, 0]\n");
  EXPECT_TRUE(has(m, "start") && has(m, "3 numbers")) << m;
  m = errorOf("start: [0, 0, 0]\n");
  EXPECT_TRUE(has(m, "missing key 'name'")) << m;
  m = errorOf(kHeader + "obstacle: []\n");
  EXPECT_TRUE(has(m, "unknown key 'obstacle'")) << m;
  m = errorOf(kHeader + "obstacles: {type: circle}\n");
  EXPECT_TRUE(has(m, "obstacles: expected a sequence")) << m;
  m = errorOf("name: [unclosed\n");
  EXPECT_TRUE(has(m, "not valid YAML")) << m;
  EXPECT_THROW(iwander_cbmpc::sim::loadWorldFile("/nonexistent/world.yaml"), WorldFileError);
}

// ---- the shipped worlds -----------------------------------------------------------------------

namespace {
WorldFile shipped(const std::string& name) {
  return iwander_cbmpc::sim::loadWorldFile(std::string(IWANDER_WORLDS_DIR) + "/" + name);
}
}  // namespace

TEST(ShippedWorlds, UCorridor) {
  const WorldFile f = shipped("u_corridor.yaml");
  EXPECT_EQ(f.name, "u_corridor");
  ASSERT_TRUE(f.has_goal);
  // Centred in the 1.30 m corridor the 0.80 m wide footprint has 0.25 m each side.
  EXPECT_NEAR(f.world.clearance(WorldPose(0.6, 0.0, 0.0), kFootprint), 0.25, kTol);
  EXPECT_NEAR(f.world.clearance(WorldPose(0.6, 1.4, kPi), kFootprint), 0.25, 1e-12);
  // Start and B lie 1.2 m outside the open ends: the front corners (-0.75, +-0.40) are
  // sqrt(0.75^2 + 0.25^2) from the walls' ends.
  EXPECT_NEAR(f.world.clearance(f.start, kFootprint), std::hypot(0.75, 0.25), kTol);
  EXPECT_NEAR(f.world.clearance(WorldPose(f.goal.x(), f.goal.y(), 0.0), kFootprint),
              std::hypot(0.75, 0.25), 1e-12);
  // The divider is 0.10 m thick: its end is a face the LiDARs can see.
  EXPECT_NEAR(f.world.rayCast(Point2(5.0, 0.7), Vec2(-1, 0)), 0.3, kTol);
  ASSERT_FALSE(f.route.empty());
  EXPECT_EQ(f.route.back(), f.goal);
  // Width by ray: 0.65 m to each side of the lower leg's centre line.
  EXPECT_NEAR(f.world.rayCast(Point2(2, 0), Vec2(0, 1)), 0.65, kTol);
  EXPECT_NEAR(f.world.rayCast(Point2(2, 0), Vec2(0, -1)), 0.65, kTol);
  // The centre line through the U is free all the way: 4.7 + 0.7 + 1.4 + 0.7 + 4.7 = 12.2 m.
  for (double x = 0.6; x <= 5.35; x += 0.05) {
    EXPECT_FALSE(f.world.collides(WorldPose(x, 0.0, 0.0), kFootprint)) << x;
    EXPECT_FALSE(f.world.collides(WorldPose(x, 1.4, kPi), kFootprint)) << x;
  }
}

TEST(ShippedWorlds, AbWorlds) {
  for (const std::string name : {"ab_none", "ab_front", "ab_45r", "ab_45l"}) {
    const WorldFile f = shipped(name + ".yaml");
    EXPECT_EQ(f.name, name);
    ASSERT_TRUE(f.has_goal) << name;
    EXPECT_NEAR((f.goal - f.start.head<2>()).norm(), 5.0, kTol) << name;
    EXPECT_FALSE(f.world.collides(f.start, kFootprint)) << name;
  }
  EXPECT_TRUE(shipped("ab_none.yaml").world.obstacles().empty());
  // ab_front: walking straight from A the front face (x + 0.45) meets the box face at 2.5 m.
  const World front = shipped("ab_front.yaml").world;
  EXPECT_NEAR(front.rayCast(Point2(0.45, 0.0), Vec2(1, 0)), 2.05, kTol);
  EXPECT_NEAR(front.clearance(WorldPose(2.0, 0.0, 0.0), kFootprint), 0.05, kTol);
  // ab_45r / ab_45l: walking straight, the first contact is at the front-right / front-left
  // corner, whose x then is the diamond's near corner 2.5 - 0.2 sqrt(2).
  const double contact_x = 2.5 - 0.2 * std::sqrt(2.0) - 0.45;
  for (const std::string name : {"ab_45r", "ab_45l"}) {
    const World w = shipped(name + ".yaml").world;
    EXPECT_FALSE(w.collides(WorldPose(contact_x - 1e-6, 0.0, 0.0), kFootprint)) << name;
    EXPECT_TRUE(w.collides(WorldPose(contact_x + 1e-6, 0.0, 0.0), kFootprint)) << name;
    const double side = name == "ab_45r" ? -0.40 : 0.40;
    // The front face ray from the other front corner passes by (nothing ahead of it).
    EXPECT_EQ(w.rayCast(Point2(0.45, -side), Vec2(1, 0), 10.0), kInf) << name;
    EXPECT_NEAR(w.rayCast(Point2(0.45, side), Vec2(1, 0)), contact_x, 1e-9) << name;
  }
}

namespace {

using iwander_cbmpc::sim::clearanceAhead;

TEST(WorldFileLoad, RouteEndsAtTheGoalAndReverses) {
  const WorldFile f = iwander_cbmpc::sim::parseWorldFile(
      "name: r\nstart: [0, 0, 0]\ngoal: [4, 2]\nroute: [[2, 0], [4, 0], [4, 2]]\n", "r.yaml");
  ASSERT_EQ(f.route.size(), 3u);
  EXPECT_EQ(f.route[1], Point2(4, 0));
  // Walked back: starts at B facing the last leg backwards (toward (4, 0): -y), ends at A.
  const WorldFile back = iwander_cbmpc::sim::reversed(f);
  EXPECT_EQ(back.name, "r_reversed");
  EXPECT_NEAR(back.start.x(), 4.0, 1e-12);
  EXPECT_NEAR(back.start.y(), 2.0, 1e-12);
  EXPECT_NEAR(back.start.z(), -kPi / 2, 1e-12);
  EXPECT_EQ(back.goal, Point2(0, 0));
  ASSERT_EQ(back.route.size(), 3u);
  EXPECT_EQ(back.route[0], Point2(4, 0));
  EXPECT_EQ(back.route[1], Point2(2, 0));
  EXPECT_EQ(back.route[2], Point2(0, 0));
  // Without a route: facing A.
  const WorldFile plain = iwander_cbmpc::sim::reversed(
      iwander_cbmpc::sim::parseWorldFile("name: p\nstart: [0, 0, 0]\ngoal: [0, 3]\n", "p"));
  EXPECT_NEAR(plain.start.z(), -kPi / 2, 1e-12);
  EXPECT_TRUE(plain.route.empty());
  EXPECT_THROW(iwander_cbmpc::sim::reversed(
                   iwander_cbmpc::sim::parseWorldFile("name: n\nstart: [0, 0, 0]\n", "n")),
               std::invalid_argument);

  const auto errorOfRoute = [](const std::string& text) {
    try {
      iwander_cbmpc::sim::parseWorldFile(text, "bad.yaml");
    } catch (const iwander_cbmpc::sim::WorldFileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOfRoute("name: b\nstart: [0, 0, 0]\nroute: [[1, 1]]\n").find("goal"),
            std::string::npos);  // a route needs its goal
  EXPECT_NE(errorOfRoute("name: b\nstart: [0, 0, 0]\ngoal: [2, 2]\nroute: [[1, 1]]\n")
                .find("last point"),
            std::string::npos);
  EXPECT_NE(errorOfRoute("name: b\nstart: [0, 0, 0]\ngoal: [2, 2]\nroute: [[1, .nan], [2, 2]]\n")
                .find("route[0]"),
            std::string::npos);
  EXPECT_NE(errorOfRoute("name: b\nstart: [0, 0, 0]\ngoal: [2, 2]\nroute: []\n").find("route"),
            std::string::npos);
}

TEST(WorldClearanceAhead, HandComputedDistances) {
  World w;
  w.addWall(Point2(2.0, -5.0), Point2(2.0, 5.0));  // a wall across, x = 2
  // Facing it: the front face (x = 0.45) is 1.55 m away; sideways the wall is never met.
  EXPECT_NEAR(clearanceAhead(w, kFootprint, WorldPose(0, 0, 0), Vec2(1, 0)), 1.55, 1e-9);
  EXPECT_EQ(clearanceAhead(w, kFootprint, WorldPose(0, 0, 0), Vec2(0, 1)),
            std::numeric_limits<double>::infinity());
  // Turned 90 deg: the side face leads, 2 - 0.40 = 1.60 m.
  EXPECT_NEAR(clearanceAhead(w, kFootprint, WorldPose(0, 0, kPi / 2), Vec2(1, 0)), 1.60, 1e-9);
  // Diagonal motion: the corner (0.45, 0.40) leads; along (1, 1)/sqrt2 it meets x = 2 after
  // (2 - 0.45) sqrt2 = 2.192 m. Beyond max_range: +inf.
  EXPECT_NEAR(clearanceAhead(w, kFootprint, WorldPose(0, 0, 0), Vec2(1, 1)),
              1.55 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(clearanceAhead(w, kFootprint, WorldPose(0, 0, 0), Vec2(1, 1), 2.0),
            std::numeric_limits<double>::infinity());
  // A post 3 cm wide straight ahead of the middle of the front face is seen (rays every 5 cm
  // include the face's centre).
  World post;
  post.addBox(Point2(1.0, 0.0), 0.03, 0.03);
  EXPECT_NEAR(clearanceAhead(post, kFootprint, WorldPose(0, 0, 0), Vec2(1, 0)), 1.0 - 0.015 - 0.45,
              1e-9);
}

}  // namespace

