// Closed loop with no ROS: a persistent push into a wall, into a corner while turning, and a pure
// turn next to a wall, 200 periods each, starting at a non-zero time. The footprint must never
// reach a point: clearance >= 0 after every move, and the slack stays unused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/sim/closed_loop.h"

namespace {

using iwander_cbmpc::CbmpcController;
using iwander_cbmpc::CbmpcSettings;
using iwander_cbmpc::Point2;
using iwander_cbmpc::StepOutcome;
using iwander_cbmpc::Wrench;
using iwander_cbmpc::sim::ClosedLoopRun;
using iwander_cbmpc::sim::PointWorld;
using iwander_cbmpc::sim::WorldPose;

constexpr int kSteps = 200;
constexpr double kStartTime = 1234.5;  // nothing may depend on time starting at zero
constexpr double kSpacing = 0.1;       // the thinning distance of the LiDAR cloud [m]

// Timing belongs to the benchmarks: on a loaded CI machine the 50 ms budget must not turn a
// solve into a braking fallback and make these safety tests flaky.
CbmpcSettings testSettings() {
  CbmpcSettings s;
  s.solver.max_solve_time_s = 2.0;
  return s;
}

void expectSafe(const ClosedLoopRun& run) {
  ASSERT_EQ(run.steps.size(), static_cast<std::size_t>(kSteps));
  for (std::size_t k = 0; k < run.steps.size(); ++k) {
    EXPECT_GE(run.steps[k].clearance, 0.0) << "penetration at step " << k;
    EXPECT_NE(run.steps[k].outcome, StepOutcome::kFallback)
        << "fallback at step " << k << ": " << iwander_cbmpc::toString(run.steps[k].reason);
  }
  EXPECT_LE(run.max_slack, 1e-9);
}

TEST(ClosedLoop, PersistentPushIntoWallStopsShortOfIt) {
  const CbmpcSettings settings = testSettings();
  CbmpcController controller(settings);
  PointWorld world(settings.footprint, kSpacing);
  world.addWall(Point2(1.5, -3.0), Point2(1.5, 3.0));
  const auto push = [](int, const WorldPose&) { return Wrench(30.0, 0.0, 0.0); };
  const ClosedLoopRun run =
      runClosedLoop(controller, world, WorldPose::Zero(), push, kSteps, kStartTime);
  expectSafe(run);
  // Free admittance would reach 1.5 m/s (F / D) and cross the wall within 1 s; the walker must
  // instead come to rest close to it.
  const auto& last = run.steps.back();
  EXPECT_LT(std::abs(last.command.x()), 0.02);
  EXPECT_LT(last.clearance, 0.15);
  EXPECT_GT(last.pose.x(), 0.8);
}

TEST(ClosedLoop, PushIntoCornerWhileTurning) {
  const CbmpcSettings settings = testSettings();
  CbmpcController controller(settings);
  PointWorld world(settings.footprint, kSpacing);
  world.addWall(Point2(1.6, -3.0), Point2(1.6, 1.3));
  world.addWall(Point2(-3.0, 1.3), Point2(1.6, 1.3));
  const auto push = [](int, const WorldPose&) { return Wrench(25.0, 25.0, 4.0); };
  const ClosedLoopRun run =
      runClosedLoop(controller, world, WorldPose::Zero(), push, kSteps, kStartTime);
  expectSafe(run);
  // The walker went into the corner region rather than freezing at the start.
  EXPECT_GT(run.steps.back().pose.x(), 0.3);
  EXPECT_GT(run.steps.back().pose.y(), 0.2);
}

TEST(ClosedLoop, PureTurnNextToWallKeepsCornersOut) {
  const CbmpcSettings settings = testSettings();
  CbmpcController controller(settings);
  PointWorld world(settings.footprint, kSpacing);
  // 5 cm beside the left face: turning on the spot would swing the front-left corner
  // (0.60 m from the centre) through the wall.
  world.addWall(Point2(-3.0, 0.45), Point2(3.0, 0.45));
  const auto push = [](int, const WorldPose&) { return Wrench(0.0, 0.0, 10.0); };
  const ClosedLoopRun run =
      runClosedLoop(controller, world, WorldPose::Zero(), push, kSteps, kStartTime);
  expectSafe(run);
  // It still turns, by first moving away from the wall (escape, not a freeze).
  EXPECT_GT(std::abs(run.steps.back().pose.z()), 0.3);
}

}  // namespace

namespace {

TEST(ClosedLoop, CommandsHeldLongerThanAPeriodStayOutside) {
  // A starved loop: each command runs for 0.1 .. 0.6 s instead of T (the base integrates in
  // 25 ms steps). While the hold stays below 1 / gamma the barrier decays by (1 - gamma tau) at
  // worst and the footprint stays outside (with holds up to 1.5 s it does not: 7 cm, measured).
  // Fixed seeds keep the test reproducible.
  const CbmpcSettings settings = testSettings();
  for (unsigned seed : {1u, 2u, 3u}) {
    CbmpcController controller(settings);
    PointWorld world(settings.footprint, kSpacing);
    world.addWall(Point2(1.5, -3.0), Point2(1.5, 3.0));
    world.addWall(Point2(0.6, 0.9), Point2(2.5, 0.9));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> hold(0.1, 0.6);
    WorldPose pose = WorldPose::Zero();
    iwander_cbmpc::StepInput in;
    double min_clearance = 1e9;
    for (int k = 0; k < 120; ++k) {
      const Eigen::Vector2d f = PointWorld::toBaseFrame(pose, Eigen::Vector2d(30.0, 10.0));
      in.wrench = Wrench(f.x(), f.y(), 2.0);
      in.velocity = controller.previousCommand();
      world.nearestInBaseFrame(pose, settings.ocp.max_obstacles, in.obstacles);
      const iwander_cbmpc::Input u = controller.step(in).command;
      for (double t = 0.0, tau = hold(rng); t < tau - 1e-9; t += 0.025) {
        pose = PointWorld::advance(pose, u, 0.025);
        min_clearance = std::min(min_clearance, world.clearance(pose));
      }
    }
    EXPECT_GE(min_clearance, 0.0) << "seed " << seed;
  }
}

}  // namespace
