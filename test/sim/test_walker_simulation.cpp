// Whole trials in the simulator: the paper's unforeseen-obstacle task with a blindfolded user.
#include <gtest/gtest.h>

#include <string>

#include "iwander_cbmpc/sim/walker_simulation.h"

namespace {

using namespace iwander_cbmpc::sim;

WorldFile world(const std::string& name) {
  return loadWorldFile(std::string(IWANDER_WORLDS_DIR) + "/" + name + ".yaml");
}

TEST(WalkerSimulation, CbmpcReachesBPastTheFrontObstacleWithoutCollision) {
  for (unsigned seed : {1u, 2u}) {
    TrialSettings s;
    s.controller = ControllerKind::kCbmpc;
    s.cbmpc.solver.max_solve_time_s = 2.0;  // timing belongs to the benchmarks
    s.seed = seed;
    const TrialResult r = runTrial(world("ab_front"), s);
    EXPECT_TRUE(r.reached_goal) << "seed " << seed << ": " << r.duration_s << " s";
    EXPECT_TRUE(r.collisions.empty()) << "seed " << seed;
    EXPECT_GT(r.min_clearance, 0.0) << "seed " << seed;
    EXPECT_EQ(r.fallbacks, 0) << "seed " << seed << ": " << r.last_fallback;
  }
}

TEST(WalkerSimulation, CbmpcPassesTheDiagonalObstaclesWithoutContact) {
  // The 45 deg L box touched the footprint's front-right corner until -Inf returns were placed
  // next to the sensor and points near the footprint were thinned finer (scan_fusion.h).
  for (const char* name : {"ab_45l", "ab_45r"}) {
    TrialSettings s;
    s.controller = ControllerKind::kCbmpc;
    s.cbmpc.solver.max_solve_time_s = 2.0;
    const TrialResult r = runTrial(world(name), s);
    EXPECT_TRUE(r.reached_goal) << name;
    EXPECT_TRUE(r.collisions.empty()) << name;
    EXPECT_GT(r.min_clearance, 0.0) << name;
  }
}

TEST(WalkerSimulation, FreeSpaceBothReachB) {
  for (ControllerKind kind : {ControllerKind::kCbmpc, ControllerKind::kAdmittance}) {
    TrialSettings s;
    s.controller = kind;
    s.cbmpc.solver.max_solve_time_s = 2.0;
    const TrialResult r = runTrial(world("ab_none"), s);
    EXPECT_TRUE(r.reached_goal) << toString(kind);
    EXPECT_TRUE(r.collisions.empty()) << toString(kind);
    EXPECT_NEAR(r.path_length, 4.86, 0.3) << toString(kind);  // A to B is about 5 m
  }
}

TEST(WalkerSimulation, ReproducibleFromTheSeed) {
  TrialSettings s;
  s.controller = ControllerKind::kCbmpc;
  s.cbmpc.solver.max_solve_time_s = 2.0;
  s.timeout_s = 5.0;
  const TrialResult a = runTrial(world("ab_front"), s);
  const TrialResult b = runTrial(world("ab_front"), s);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.trajectory[k], b.trajectory[k]) << "period " << k;
  }
  s.seed = 7;
  const TrialResult c = runTrial(world("ab_front"), s);
  EXPECT_NE(a.trajectory.back(), c.trajectory.back()) << "another seed, another noise";
}

TEST(WalkerSimulation, BlindfoldedUserNeedsAGoal) {
  WorldFile w = world("ab_none");
  w.has_goal = false;
  EXPECT_THROW(runTrial(w, TrialSettings()), std::invalid_argument);
}

}  // namespace
