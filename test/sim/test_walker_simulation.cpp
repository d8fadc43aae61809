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

TEST(WalkerSimulation, CbmpcWalksTheCorridorBothWaysWithoutContact) {
  // The paper's structured task: a sighted user along the U corridor's centre line, both
  // directions. Before two fixes the rear-left corner touched the divider in the upper leg
  // (a -Inf fan thinned to one point; a legs box hiding the wall behind the rear face).
  const WorldFile corridor = world("u_corridor");
  for (const WorldFile& w : {corridor, reversed(corridor)}) {
    TrialSettings s;
    s.controller = ControllerKind::kCbmpc;
    s.behaviour = UserBehaviour::kSighted;
    s.cbmpc.solver.max_solve_time_s = 2.0;  // timing belongs to the benchmarks
    s.timeout_s = 150.0;
    s.record_samples = false;
    const TrialResult r = runTrial(w, s);
    EXPECT_TRUE(r.reached_goal) << w.name << ": " << r.final_distance_to_goal << " m left";
    EXPECT_TRUE(r.collisions.empty()) << w.name;
    EXPECT_GT(r.min_clearance, 0.005) << w.name;
    EXPECT_EQ(r.fallbacks, 0) << w.name << ": " << r.last_fallback;
    EXPECT_GT(r.path_length, 12.0) << w.name;  // the centre line is 13.45 m from start to B
  }
}

TEST(WalkerSimulation, SamplesAndMetricsDescribeTheRun) {
  TrialSettings s;
  s.controller = ControllerKind::kAdmittance;
  const TrialResult r = runTrial(world("ab_none"), s);
  ASSERT_TRUE(r.reached_goal);
  // 40 Hz samples from t = 0 to the end, poses continuous, the metrics' path equal to the
  // integrated one, and an AC step leaves the CB-MPC fields at zero.
  ASSERT_GT(r.samples.size(), 100u);
  EXPECT_EQ(r.samples.front().time_s, 0.0);
  EXPECT_NEAR(r.samples.back().time_s, r.duration_s, 1e-9);
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    EXPECT_NEAR(r.samples[k].time_s - r.samples[k - 1].time_s, 0.025, 1e-9);
    EXPECT_LT((r.samples[k].pose - r.samples[k - 1].pose).head<2>().norm(), 0.03);
    EXPECT_EQ(r.samples[k].slack, 0.0);
    EXPECT_EQ(r.samples[k].active_faces, 0);
  }
  EXPECT_NEAR(r.metrics.path_length, r.path_length, 0.02 * r.path_length);
  EXPECT_GT(r.metrics.linear_energy, 0.0);
  EXPECT_GT(r.metrics.positive_work, 0.0);
  s.record_samples = false;
  EXPECT_TRUE(runTrial(world("ab_none"), s).samples.empty());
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
