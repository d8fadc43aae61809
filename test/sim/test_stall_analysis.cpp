// The stall analysis of the campaign (sim/stall_analysis.h) on hand-built time series: a walker
// at rest under a push is held when the push runs into an obstacle and frozen when it does not,
// and the freeze window counts creeping and flickering walkers too.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "iwander_cbmpc/sim/stall_analysis.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

constexpr double kDt = 0.025;  // 40 Hz, as the simulator records

// `seconds` of 40 Hz samples of a walker at `pose` pushed with `wrench`; `moving(i)` makes
// sample i move at 0.3 m/s instead of resting. The clearance is the world's, exactly.
std::vector<TrialSample> series(
    const World& world, const WorldPose& pose, const Wrench& wrench, double seconds,
    const std::function<bool(int)>& moving = [](int) { return false; }) {
  std::vector<TrialSample> out;
  const int n = static_cast<int>(seconds / kDt + 0.5);
  for (int i = 0; i <= n; ++i) {
    TrialSample s;
    s.time_s = i * kDt;
    s.pose = pose;
    s.wrench = wrench;
    s.velocity = moving(i) ? Input(0.3, 0.0, 0.0) : Input::Zero();
    s.clearance = world.clearance(pose, FootprintSettings());
    out.push_back(s);
  }
  return out;
}

TEST(StallAnalysis, APushIntoOpenSpaceThatDoesNotMoveTheWalkerIsAFreezeInFreeSpace) {
  const World empty;
  const auto samples = series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 3.0);
  const StallReport r = analyseStalls(empty, CbmpcSettings(), samples);
  EXPECT_NEAR(r.stalled_s, 3.0, 1e-9);
  EXPECT_NEAR(r.free_s, 3.0, 1e-9);
  EXPECT_EQ(r.held_s, 0.0);
  EXPECT_EQ(r.freezes, 1);
  EXPECT_EQ(r.free_space_freezes, 1);
  EXPECT_NEAR(r.longest_freeze_s, 3.0, 1e-9);
  EXPECT_NEAR(r.longest_freeze_at_s, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.final_push_fraction, 1.0);
  EXPECT_FALSE(r.final_held);
}

TEST(StallAnalysis, APushIntoAWallAheadIsHeld) {
  // The front face (x = 0.45) 2 cm from a wall across x = 0.47: a 20 N push forward asks for
  // 0.28 m in 2 s, far more than gamma allows toward the wall.
  World w;
  w.addWall(Point2(0.47, -2.0), Point2(0.47, 2.0));
  const StallReport r =
      analyseStalls(w, CbmpcSettings(), series(w, WorldPose::Zero(), Wrench(20, 0, 0), 3.0));
  EXPECT_NEAR(r.stalled_s, 3.0, 1e-9);
  EXPECT_NEAR(r.held_s, 3.0, 1e-9);
  EXPECT_EQ(r.freezes, 0);
  EXPECT_TRUE(r.final_held);
}

TEST(StallAnalysis, APushAlongAWallOrAwayFromItIsFreeAndAFreezeAtAnObstacle) {
  // A wall 2 cm beside the left face (y = 0.42): pushing forward slides along it, pushing
  // right moves away from it. Neither breaks the CBF bound, so resting under them is a freeze,
  // and it happens 2 cm from the wall: at an obstacle, not in free space.
  World w;
  w.addWall(Point2(-3.0, 0.42), Point2(3.0, 0.42));
  for (const Wrench& push : {Wrench(20, 0, 0), Wrench(0, -20, 0)}) {
    const StallReport r =
        analyseStalls(w, CbmpcSettings(), series(w, WorldPose::Zero(), push, 3.0));
    EXPECT_NEAR(r.free_s, 3.0, 1e-9) << push.transpose();
    EXPECT_EQ(r.freezes, 1) << push.transpose();
    EXPECT_EQ(r.free_space_freezes, 0) << push.transpose();
    EXPECT_NEAR(r.longest_freeze_clearance, 0.02, 1e-6) << push.transpose();
  }
  // Pushing left, into the wall, is held.
  const StallReport into =
      analyseStalls(w, CbmpcSettings(), series(w, WorldPose::Zero(), Wrench(0, 20, 0), 3.0));
  EXPECT_EQ(into.freezes, 0);
  EXPECT_NEAR(into.held_s, 3.0, 1e-9);
}

TEST(StallAnalysis, AMovingWalkerOrAUserWhoDoesNotPushIsNoStall) {
  const World empty;
  const StallReport moving = analyseStalls(
      empty, CbmpcSettings(),
      series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 3.0, [](int) { return true; }));
  EXPECT_EQ(moving.stalled_s, 0.0);
  EXPECT_EQ(moving.freezes, 0);
  // 4 N and 2.9 N m are below the push thresholds (5 N, 3 N m).
  const StallReport weak = analyseStalls(
      empty, CbmpcSettings(), series(empty, WorldPose::Zero(), Wrench(4, 0, 2.9), 3.0));
  EXPECT_EQ(weak.stalled_s, 0.0);
  EXPECT_EQ(weak.freezes, 0);
  EXPECT_DOUBLE_EQ(weak.final_push_fraction, 0.0);
  // A torque alone of 3 N m is a push: turning in open space is free.
  const StallReport turn = analyseStalls(
      empty, CbmpcSettings(), series(empty, WorldPose::Zero(), Wrench(0, 0, 3.0), 3.0));
  EXPECT_EQ(turn.freezes, 1);
}

TEST(StallAnalysis, TheFreezeNeedsOneSecondOfFreeStallInTwo) {
  const World empty;
  const CbmpcSettings c;
  // 0.95 s at rest, then moving: no freeze; 1.0 s (40 samples): a freeze.
  for (const auto& [rest_samples, freezes] : {std::pair<int, int>{38, 0}, {40, 1}}) {
    const int last_rest = rest_samples;
    const StallReport r = analyseStalls(
        empty, c,
        series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 3.0,
               [last_rest](int i) { return i > last_rest; }));
    EXPECT_EQ(r.freezes, freezes) << rest_samples << " samples at rest";
  }
  // A creeping walker whose samples alternate, two at rest and one moving: 2/3 of every
  // window is free stall, so one freeze that lasts the whole series.
  const StallReport creep = analyseStalls(
      empty, c,
      series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 6.0, [](int i) { return i % 3 == 2; }));
  EXPECT_EQ(creep.freezes, 1);
  EXPECT_GT(creep.longest_freeze_s, 5.5);
  // One sample in three at rest: 0.67 s per window, no freeze.
  const StallReport walk = analyseStalls(
      empty, c,
      series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 6.0, [](int i) { return i % 3 != 2; }));
  EXPECT_EQ(walk.freezes, 0);
  EXPECT_GT(walk.free_s, 1.5);
  // Two freezes, 3 s apart (longer than the window): counted apart.
  const StallReport twice = analyseStalls(
      empty, c,
      series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 8.0,
             [](int i) { return i >= 60 && i < 240; }));
  EXPECT_EQ(twice.freezes, 2);
}

TEST(StallAnalysis, AFreezeIsInFreeSpaceOnlyIfAllOfItIsFarFromEverything) {
  // 0.5 s at rest 2 cm beside a wall, then 2.5 s at rest in the open (the pose jumps: a
  // hand-built series), always pushed forward, always free. The freeze is found at 1 s, in the
  // open, but began beside the wall: it is a freeze at an obstacle, at 2 cm.
  World w;
  w.addWall(Point2(-3.0, 0.42), Point2(3.0, 0.42));
  std::vector<TrialSample> samples = series(w, WorldPose::Zero(), Wrench(20, 0, 0), 0.5);
  const std::vector<TrialSample> open =
      series(w, WorldPose(0.0, -2.0, 0.0), Wrench(20, 0, 0), 2.5);
  for (std::size_t i = 1; i < open.size(); ++i) {
    TrialSample s = open[i];
    s.time_s += 0.5;
    samples.push_back(s);
  }
  const StallReport r = analyseStalls(w, CbmpcSettings(), samples);
  EXPECT_EQ(r.freezes, 1);
  EXPECT_EQ(r.free_space_freezes, 0);
  EXPECT_NEAR(r.longest_freeze_clearance, 0.02, 1e-6);
  // The open part alone is a freeze in free space.
  const StallReport alone = analyseStalls(w, CbmpcSettings(), open);
  EXPECT_EQ(alone.free_space_freezes, 1);
}

TEST(StallAnalysis, InvalidCriteriaAreRejected) {
  const World empty;
  const auto samples = series(empty, WorldPose::Zero(), Wrench(20, 0, 0), 1.0);
  StallCriteria c;
  c.rest_speed = 0.0;
  EXPECT_THROW(analyseStalls(empty, CbmpcSettings(), samples, c), std::invalid_argument);
  c = StallCriteria();
  c.bound_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(analyseStalls(empty, CbmpcSettings(), samples, c), std::invalid_argument);
  c = StallCriteria();
  c.freeze_window_s = 0.5;  // shorter than freeze_duration_s
  EXPECT_THROW(analyseStalls(empty, CbmpcSettings(), samples, c), std::invalid_argument);
  // Fewer than two samples: nothing to say.
  EXPECT_EQ(analyseStalls(empty, CbmpcSettings(), {}).stalled_s, 0.0);
}

}  // namespace
