// The randomised campaign's building blocks: episodes are reproducible and well formed, and
// the "blocked" test finds paths by hand-computed cases.
#include <gtest/gtest.h>

#include <set>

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

TEST(Campaign, DiscPathAroundAWallAndThroughAGap) {
  World w;
  // A wall across x = 2 from y = -1 to y = 1: a disc of radius 0.4 goes around it.
  w.addWall(Point2(2.0, -1.0), Point2(2.0, 1.0), 0.1);
  EXPECT_TRUE(discPathExists(w, Point2(0, 0), Point2(4, 0), 0.4));
  // Closed off into a 10 x 10 room: no way out.
  World room = w;
  room.addWall(Point2(-5, -5), Point2(5, -5));
  room.addWall(Point2(5, -5), Point2(5, 5));
  room.addWall(Point2(5, 5), Point2(-5, 5));
  room.addWall(Point2(-5, 5), Point2(-5, -5));
  EXPECT_TRUE(discPathExists(room, Point2(0, 0), Point2(4, 0), 0.4));  // around inside
  EXPECT_FALSE(discPathExists(room, Point2(0, 0), Point2(7, 0), 0.4));  // B outside the room
  // A door: a wall across the room with a 1.0 m gap passes a 0.8 m disc, a 0.7 m gap does not.
  World door = room;
  door.addWall(Point2(3.0, -5.0), Point2(3.0, -0.5), 0.1);
  door.addWall(Point2(3.0, 0.5), Point2(3.0, 5.0), 0.1);
  World narrow = room;
  narrow.addWall(Point2(3.0, -5.0), Point2(3.0, -0.35), 0.1);
  narrow.addWall(Point2(3.0, 0.35), Point2(3.0, 5.0), 0.1);
  EXPECT_TRUE(discPathExists(door, Point2(0, 2), Point2(4, 0), 0.4));
  EXPECT_FALSE(discPathExists(narrow, Point2(0, 2), Point2(4, 0), 0.4));
}

}  // namespace
