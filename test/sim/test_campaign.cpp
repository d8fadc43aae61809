// The randomised campaign's building blocks: episodes are reproducible and well formed, sighted
// routes are walkable, and the "blocked" test finds footprint paths by hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "iwander_cbmpc/sim/campaign.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

TEST(Campaign, EpisodesAreReproducibleAndWellFormed) {
  std::set<int> kinds;
  for (int i = 1; i <= 60; ++i) {
    const CampaignEpisode a = makeEpisode(7, i);
    const CampaignEpisode b = makeEpisode(7, i);
    EXPECT_EQ(a.kind, b.kind) << i;
    EXPECT_EQ(a.seed, b.seed) << i;
    EXPECT_EQ(a.world.world.obstacles().size(), b.world.world.obstacles().size()) << i;
    EXPECT_EQ(a.subject.user.preferred_speed, b.subject.user.preferred_speed) << i;
    kinds.insert(static_cast<int>(a.kind));
    // Start free with room, B free in any heading; sighted users have a route ending at B.
    EXPECT_GE(a.world.world.clearance(a.world.start, FootprintSettings()), 0.15) << i;
    EXPECT_FALSE(a.world.world.collides(WorldPose(a.world.goal.x(), a.world.goal.y(), 0.7),
                                        FootprintSettings()))
        << i;
    if (a.behaviour == UserBehaviour::kSighted) {
      ASSERT_FALSE(a.world.route.empty()) << i;
      EXPECT_EQ(a.world.route.back(), a.world.goal) << i;
    }
  }
  EXPECT_EQ(kinds.size(), 6u) << "every world kind appears in 60 episodes";
  // Another seed, another episode.
  EXPECT_NE(makeEpisode(7, 3).seed, makeEpisode(8, 3).seed);
}

TEST(Campaign, SightedRoutesAreWalkableInTheWalkersOwnHeading) {
  // A sighted user stops before what it sees in its way, so a route must not run into the
  // corridor's box: it leads through the gap beside it. Every
  // sighted route, walked at heading 0 (the corridors run along x; the L-corner's second leg
  // is wide enough for the walker's length), keeps more than 1 cm from everything.
  const FootprintSettings footprint;
  int with_box = 0;
  for (int i = 1; i <= 200; ++i) {
    const CampaignEpisode e = makeEpisode(1, i);
    if (e.behaviour != UserBehaviour::kSighted) continue;
    if (e.kind == WorldKind::kCorridor && e.world.world.obstacles().size() == 3) {
      ++with_box;
      EXPECT_EQ(e.world.route.size(), 3u) << i;
    }
    Point2 from = e.world.start.head<2>();
    for (const Point2& to : e.world.route) {
      const int n = static_cast<int>((to - from).norm() / 0.01) + 1;
      for (int j = 0; j <= n; ++j) {
        const Point2 p = from + (to - from) * (static_cast<double>(j) / n);
        ASSERT_GT(e.world.world.clearance(WorldPose(p.x(), p.y(), 0.0), footprint), 0.01)
            << "episode " << i << " at (" << p.x() << ", " << p.y() << ")";
      }
      from = to;
    }
  }
  EXPECT_GT(with_box, 5) << "corridors with a box among the first 200 episodes";
}

// A closed room from (-2, -2.5) to (6, 3.5): the searched area goes around everything, so
// every case below is shut in.
World room() {
  World w;
  w.addWall(Point2(-2.0, -2.5), Point2(6.0, -2.5));
  w.addWall(Point2(6.0, -2.5), Point2(6.0, 3.5));
  w.addWall(Point2(6.0, 3.5), Point2(-2.0, 3.5));
  w.addWall(Point2(-2.0, 3.5), Point2(-2.0, -2.5));
  return w;
}

TEST(Campaign, FootprintPathAroundAWallAndThroughADoor) {
  const FootprintSettings walker;  // 0.9 m long (x), 0.8 m wide (y)
  constexpr double kMargin = 0.01;
  // A wall across x = 2 from y = -1 to y = 1: the walker goes around it, inside the room.
  World w = room();
  w.addWall(Point2(2.0, -1.0), Point2(2.0, 1.0), 0.1);
  EXPECT_TRUE(footprintPathExists(w, WorldPose(0, 0, 0), Point2(4, 0), walker, kMargin));
  // B outside the room: no way.
  EXPECT_FALSE(footprintPathExists(w, WorldPose(0, 0, 0), Point2(7, 0), walker, kMargin));
  // A wall across the room at x = 3 with a door: 0.85 m passes the 0.8 m wide walker head on
  // (2.5 cm a side), 0.81 m does not with a 1 cm margin (0.5 cm a side), nor does 0.75 m.
  const auto door = [](double width) {
    World d = room();
    d.addWall(Point2(3.0, -2.5), Point2(3.0, -0.5 * width), 0.1);
    d.addWall(Point2(3.0, 0.5 * width), Point2(3.0, 3.5), 0.1);
    return d;
  };
  const WorldPose a(0, 2, 0);
  const Point2 b(4.5, 0);
  EXPECT_TRUE(footprintPathExists(door(0.85), a, b, walker, kMargin));
  EXPECT_FALSE(footprintPathExists(door(0.81), a, b, walker, kMargin));
  EXPECT_FALSE(footprintPathExists(door(0.75), a, b, walker, kMargin));
  // The same 0.85 m door behind a slot 0.9 m deep (a second wall 0.9 m before it): the walker
  // cannot line up with the door, 0.9 m long and 1.2 m across its diagonal. A disc of the
  // walker's width (0.8 m) would pass; the footprint search does not.
  World slot = door(0.85);
  slot.addWall(Point2(2.0, -1.0), Point2(2.0, 1.0), 0.1);  // x = 1.95 .. 2.05: 0.9 m to 2.95
  EXPECT_FALSE(footprintPathExists(slot, a, b, walker, kMargin));
}

TEST(Campaign, FootprintPathTurnsTheWalkerWhereItMust) {
  // A 0.85 m gap in a wall along x at y = 1.5, B behind it. Facing +x the walker is 0.9 m long
  // across the gap and cannot pass; turned by 90 deg it is 0.8 m wide there and can. With one
  // heading (no turning) there is no way; with 36 the search finds the turn.
  const FootprintSettings walker;
  World w = room();
  w.addWall(Point2(-2.0, 1.5), Point2(-0.425, 1.5), 0.1);
  w.addWall(Point2(0.425, 1.5), Point2(6.0, 1.5), 0.1);
  EXPECT_TRUE(footprintPathExists(w, WorldPose(0, 0, 0), Point2(0, 2.7), walker, 0.01));
  EXPECT_FALSE(footprintPathExists(w, WorldPose(0, 0, 0), Point2(0, 2.7), walker, 0.01, 0.05, 1));
  // Already turned, one heading is enough.
  EXPECT_TRUE(footprintPathExists(w, WorldPose(0, 0, 1.5707963267948966), Point2(0, 2.7), walker,
                                  0.01, 0.05, 1));
}

// Corridor gaps 12-18 cm wider than the walker, entered skewed 0.06-0.09 rad: the walls come
// within the corner LiDARs' range_min and read "too close". In episodes 35 and 657 of seed 1
// their near ends held the walker at the gap for 80 s while the user pushed, unless near ends
// beside a corner may take either face (core/footprint_cbf.h). In 540 and 792 the walker crept
// on skewed, the user turning it (0.5-0.8 N m) and the plan postponing the turn, until the wall
// ahead stopped it 4-15 mm away, unless the reference's yaw starts from the model's own state
// where nothing holds the turn (CbmpcController::yawFollowsModel). A 2 s budget keeps the
// machine's speed out of it.
TEST(Campaign, CorridorGapsTheWalkerFitsThroughAreWalkedThrough) {
  CampaignSettings settings;
  settings.seed = 1;
  settings.only = {35, 657, 540, 792};
  settings.max_solve_time_s = 2.0;
  const std::vector<EpisodeOutcome> outcomes = runCampaign(settings);
  ASSERT_EQ(outcomes.size(), 4u);
  for (const EpisodeOutcome& o : outcomes) {
    SCOPED_TRACE("episode " + std::to_string(o.episode.index));
    EXPECT_EQ(o.episode.kind, WorldKind::kCorridor);
    EXPECT_TRUE(o.cbmpc.reached_goal) << o.cbmpc_unreached;
    EXPECT_EQ(o.cbmpc_stalls.freezes, 0) << "longest " << o.cbmpc_stalls.longest_freeze_s << " s";
    EXPECT_EQ(o.cbmpc.collisions, 0);
    // The margin is kept: passing a near end on the smaller face may not bring the walker
    // closer than a few millimetres below the 1 cm safety margin.
    EXPECT_GE(o.cbmpc.min_clearance_m, 0.007);
  }
}

// Episode 598: a corridor gap 6.6 cm wider than the walker, 3.3 cm a side. Measured points of
// the wall 2 cm beside the walker's side, just ahead of the front corner where the corner
// LiDAR's range_min ends, were held by the front face (the side face only from floor +
// corner_face_margin), so the walker crept at gamma (h_front - floor); the yaw band's 2e-4
// rad/s against the user added up over the creep into the skew that held it; and the stopping
// guard cut commands whose rotation bent a substep's path, even where it turned away. It
// froze 32-45 s there unless side-surface samples take either face, the band is 1e-5 and the
// guard's arc offset is zero at the substeps' ends. Episodes 695 and 939: blindfolded users
// backing and turning away from a box corner the walker rested against, frozen 1.3-1.6 s by
// that guard. A 2 s budget keeps the machine's speed out of it.
TEST(Campaign, AGapThreeCentimetresASideAndBoxesTurnedAwayFromDoNotFreezeTheWalker) {
  CampaignSettings settings;
  settings.seed = 1;
  settings.only = {598, 695, 939};
  settings.max_solve_time_s = 2.0;
  const std::vector<EpisodeOutcome> outcomes = runCampaign(settings);
  ASSERT_EQ(outcomes.size(), 3u);
  for (const EpisodeOutcome& o : outcomes) {
    SCOPED_TRACE("episode " + std::to_string(o.episode.index));
    EXPECT_EQ(o.cbmpc_stalls.freezes, 0) << "longest " << o.cbmpc_stalls.longest_freeze_s << " s";
    EXPECT_EQ(o.cbmpc.collisions, 0);
    EXPECT_GE(o.cbmpc.min_clearance_m, 0.007);
  }
  EXPECT_EQ(outcomes[0].episode.kind, WorldKind::kCorridor);
  EXPECT_TRUE(outcomes[0].cbmpc.reached_goal) << outcomes[0].cbmpc_unreached;
}

TEST(Campaign, RunRejectsAnEpisodeListedTwiceOrBelowOne) {
  CampaignSettings twice;
  twice.only = {3, 5, 3};
  EXPECT_THROW(runCampaign(twice), std::invalid_argument);
  CampaignSettings zero;
  zero.only = {0};
  EXPECT_THROW(runCampaign(zero), std::invalid_argument);
}

TEST(Campaign, FootprintPathRejectsBadArguments) {
  const World w;
  const FootprintSettings f;
  EXPECT_THROW(footprintPathExists(w, WorldPose(0, 0, 0), Point2(1, 0), f, 0.01, 0.0),
               std::invalid_argument);
  EXPECT_THROW(footprintPathExists(w, WorldPose(0, 0, 0), Point2(1, 0), f, -0.01),
               std::invalid_argument);
  EXPECT_THROW(footprintPathExists(w, WorldPose(0, 0, 0), Point2(1, 0), f, 0.01, 0.05, 0),
               std::invalid_argument);
  EXPECT_THROW(footprintPathExists(w, WorldPose(0, 0, 0), Point2(NAN, 0), f, 0.01),
               std::invalid_argument);
  // A start that touches the world has no path.
  World wall;
  wall.addWall(Point2(0.45, -1.0), Point2(0.45, 1.0));
  EXPECT_FALSE(footprintPathExists(wall, WorldPose(0, 0, 0), Point2(-2, 0), f, 0.01));
}

}  // namespace
