// The shipped office floor (config/worlds/office.yaml on a map_server map): its map reads as
// drawn, unknown_is_occupied closes the dotted wall, the route is free at every waypoint, and
// the CB-MPC walks the sighted route through its four doors to B without contact.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "iwander_cbmpc/sim/map_file.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {
namespace {

const std::string kWorlds = IWANDER_WORLDS_DIR;

TEST(OfficeWorld, TheMapIsTheFloorPlan) {
  const WorldFile office = loadWorldFile(kWorlds + "/office.yaml");
  ASSERT_EQ(office.world.grids().size(), 1u);
  const OccupancyGrid& g = office.world.grids().front();
  EXPECT_EQ(g.width(), 1000);
  EXPECT_EQ(g.height(), 1000);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_TRUE(g.unknownIsOccupied());
  const auto cell = [&](double x, double y) { return g.state(int(x / 0.05), int(y / 0.05)); };
  EXPECT_EQ(cell(0.5, 0.5), CellState::kUnknown);    // outside the building
  EXPECT_EQ(cell(12.0, 18.5), CellState::kFree);     // the start room
  EXPECT_EQ(cell(20.0, 22.93), CellState::kOccupied);  // the main corridor's south wall
  EXPECT_EQ(cell(17.5, 28.0), CellState::kUnknown);  // under a desk island
  // The doors of the route: D1 1.2 m, D2 1.2 m, D3 1.1 m, D4 1.0 m wide. Along each door's
  // line the free run between the jambs has that width.
  const auto freeRun = [&](double x, double y, double dx, double dy) {
    double a = 0.0, b = 0.0;
    while (cell(x - (a + 0.05) * dx, y - (a + 0.05) * dy) == CellState::kFree) a += 0.05;
    while (cell(x + (b + 0.05) * dx, y + (b + 0.05) * dy) == CellState::kFree) b += 0.05;
    return a + b + 0.05;
  };
  EXPECT_NEAR(freeRun(12.0, 22.93, 1, 0), 1.2, 0.051);
  EXPECT_NEAR(freeRun(13.25, 32.0, 1, 0), 1.2, 0.051);
  EXPECT_NEAR(freeRun(14.58, 40.0, 0, 1), 1.1, 0.051);
  EXPECT_NEAR(freeRun(34.0, 40.0, 0, 1), 1.0, 0.051);
}

TEST(OfficeWorld, UnknownIsOccupiedClosesTheDottedWall) {
  // The south wall (y 1.0 .. 1.2) is uncertain in every third pixel column from x = 30 m: a
  // ray down such a column stops at the wall only when unknown cells are solid.
  const WorldFile office = loadWorldFile(kWorlds + "/office.yaml");
  const Point2 inside(30.025, 3.0);
  EXPECT_NEAR(office.world.rayCast(inside, Eigen::Vector2d(0, -1), 5.0), 1.8, 1e-9);
  World open;
  open.addGrid(loadOccupancyMap(kWorlds + "/office_floor.yaml", false));
  EXPECT_EQ(open.rayCast(inside, Eigen::Vector2d(0, -1), 5.0),
            std::numeric_limits<double>::infinity());
  // A column beside it is solid wall either way.
  EXPECT_NEAR(open.rayCast(Point2(30.075, 3.0), Eigen::Vector2d(0, -1), 5.0), 1.8, 1e-9);
}

TEST(OfficeWorld, TheRouteIsFreeForTheFootprint) {
  const WorldFile office = loadWorldFile(kWorlds + "/office.yaml");
  const FootprintSettings footprint;
  EXPECT_GT(office.world.clearance(office.start, footprint), 0.3);
  Point2 from = office.start.head<2>();
  for (const Point2& to : office.route) {
    // Facing along the leg, as the sighted user turns the walker.
    const double heading = std::atan2(to.y() - from.y(), to.x() - from.x());
    EXPECT_GT(office.world.clearance(WorldPose(to.x(), to.y(), heading), footprint), 0.05)
        << "waypoint (" << to.x() << ", " << to.y() << ")";
    from = to;
  }
}

TEST(OfficeWorld, TheCbmpcWalksTheRouteThroughFourDoorsWithoutContact) {
  const WorldFile office = loadWorldFile(kWorlds + "/office.yaml");
  TrialSettings s;
  s.controller = ControllerKind::kCbmpc;
  s.behaviour = UserBehaviour::kSighted;
  s.timeout_s = 150.0;
  s.record_samples = false;
  const TrialResult r = runTrial(office, s);
  EXPECT_TRUE(r.reached_goal) << "after " << r.duration_s << " s";
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_GT(r.min_clearance, 0.01);
}

}  // namespace
}  // namespace sim
}  // namespace iwander_cbmpc
