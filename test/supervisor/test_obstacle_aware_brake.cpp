// The obstacle-aware brake against hand-computed stops, and the latency hook's distribution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "iwander_cbmpc/core/braking.h"
#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/supervisor/obstacle_aware_brake.h"
#include "iwander_cbmpc/supervisor/solve_latency_injection.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::supervisor;

// Distance travelled along x by a sequence of commands held for T each, applied from rest
// heading (straight motion only).
double travel(const InputSequence& u, double step_s) {
  double d = 0.0;
  for (const Input& c : u) d += c.x() * step_s;
  return d;
}

InputSequence gentleStop(const CbmpcSettings& s, Input u1, Input u2) {
  InputSequence out;
  for (int k = 0; k < 100; ++k) {
    const Input u = brakingCommand(s.braking, u1, u2, s.ocp.step_s);
    out.push_back(u);
    if (u.isZero(0.0)) break;
    u2 = u1;
    u1 = u;
  }
  return out;
}

TEST(ObstacleAwareBrake, WithoutPointsItIsTheGentleStop) {
  CbmpcSettings s;
  ObstacleAwareBrake brake(s);
  const Input u(0.5, 0.1, 0.2);
  const BrakeDecision d = brake.decide({}, u, u);
  EXPECT_EQ(d.profile, BrakeProfile::kGentle);
  EXPECT_TRUE(d.keeps_floor);
  EXPECT_EQ(d.command, brakingCommand(s.braking, u, u, s.ocp.step_s));
}

TEST(ObstacleAwareBrake, AWallTooCloseForTheGentleStopGetsTheFirmOne) {
  // Forward at 0.5 m/s from constant speed. Hand-computed, T = 0.1 s, deceleration 1 m/s^2:
  // the firm stop commands 0.4, 0.3, 0.2, 0.1, 0 m/s and travels 0.10 m; the gentle one ramps
  // the deceleration at 4 m/s^3 and travels farther (0.15 m: computed below from core/braking).
  CbmpcSettings s;
  const double T = s.ocp.step_s;
  const Input u(0.5, 0.0, 0.0);
  const InputSequence gentle = gentleStop(s, u, u);
  const double gentle_travel = travel(gentle, T);
  const double firm_travel = 0.4 * T + 0.3 * T + 0.2 * T + 0.1 * T;
  ASSERT_GT(gentle_travel, firm_travel + 0.02);
  // A wall point straight ahead, margin + halfway between the two stopping distances beyond the
  // front face: the gentle stop would end inside the safety margin, the firm one does not.
  const double gap = s.ocp.safety_margin + 0.5 * (gentle_travel + firm_travel);
  const Point2 wall(s.footprint.half_length + gap, 0.0);
  ObstacleAwareBrake brake(s);
  const BrakeDecision d = brake.decide({wall}, u, u);
  EXPECT_EQ(d.profile, BrakeProfile::kFirm);
  EXPECT_TRUE(d.keeps_floor);
  EXPECT_NEAR(d.command.x(), 0.4, 1e-12);
  EXPECT_NEAR(d.min_margin, gap - firm_travel - s.ocp.safety_margin, 1e-9);
}

TEST(ObstacleAwareBrake, NoStopPossibleTakesTheLargestMarginAndSaysSo) {
  CbmpcSettings s;
  const Input u(1.0, 0.0, 0.0);
  const Point2 wall(s.footprint.half_length + 0.30, 0.0);  // 1 m/s, 0.30 m: nothing stops in time
  ObstacleAwareBrake brake(s);
  const BrakeDecision d = brake.decide({wall}, u, u);
  EXPECT_FALSE(d.keeps_floor);
  EXPECT_LT(d.min_margin, 0.0);
  EXPECT_NE(d.profile, BrakeProfile::kGentle);  // the firmest stop loses the least
  EXPECT_LT(d.command.x(), 1.0);
}

TEST(ObstacleAwareBrake, MovingAwayFromAPointKeepsTheGentleStop) {
  CbmpcSettings s;
  const Input u(-0.5, 0.0, 0.0);  // backing away from a point just ahead
  const Point2 ahead(s.footprint.half_length + 0.02, 0.0);
  ObstacleAwareBrake brake(s);
  const BrakeDecision d = brake.decide({ahead}, u, u);
  EXPECT_EQ(d.profile, BrakeProfile::kGentle);
  EXPECT_TRUE(d.keeps_floor);
}

TEST(ObstacleAwareBrake, AHistoryBeyondTheLimitsIsClampedFirst) {
  CbmpcSettings s;
  ObstacleAwareBrake brake(s);
  const Input huge(1e10, -1e10, std::numeric_limits<double>::quiet_NaN());
  const BrakeDecision d = brake.decide({}, huge, huge);
  ASSERT_TRUE(d.command.allFinite());
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(d.command[i]), s.ocp.input_limit[i]);
}

TEST(ObstacleAwareBrake, EveryProfileStaysWithinTheDecelerationLimit) {
  CbmpcSettings s;
  ObstacleAwareBrake brake(s);
  const double T = s.ocp.step_s;
  // Points all around, close: whichever profile is chosen, its first step decelerates at most
  // at the limit, channel by channel, and never adds speed.
  const PointList points{Point2(0.5, 0.0), Point2(-0.5, 0.1), Point2(0.1, 0.45), Point2(0.0, -0.45)};
  for (const Input& u : {Input(0.6, 0.3, 0.8), Input(-0.2, 0.5, -1.0), Input(0.0, 0.0, 1.5)}) {
    const BrakeDecision d = brake.decide(points, u, u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(d.command[i]), std::abs(u[i]) + 1e-12);
      EXPECT_LE(std::abs(d.command[i] - u[i]) / T, s.braking.deceleration[i] + 1e-9);
    }
  }
}

TEST(SolveLatencyInjection, SeededAndParetoTailed) {
  LatencyInjectionSettings s;
  s.probability = 0.3;
  s.scale_s = 0.02;
  s.shape = 1.2;
  s.max_delay_s = 5.0;
  s.seed = 7;
  SolveLatencyInjection a(s), b(s);
  const int n = 200000;
  int delayed = 0, beyond = 0;
  for (int i = 0; i < n; ++i) {
    const double d = a.nextDelay();
    ASSERT_EQ(d, b.nextDelay());  // the same seed, the same sequence
    ASSERT_TRUE(d == 0.0 || (d >= s.scale_s && d <= s.max_delay_s));
    if (d > 0.0) ++delayed;
    if (d > 0.08) ++beyond;
  }
  EXPECT_NEAR(static_cast<double>(delayed) / n, 0.3, 0.005);
  // P(delay > 80 ms) = p (x_m / 0.08)^alpha = 0.3 * 0.25^1.2 = 0.0568.
  EXPECT_NEAR(static_cast<double>(beyond) / n, 0.3 * std::pow(0.25, 1.2), 0.003);
}

TEST(SolveLatencyInjection, InvalidSettingsAreRefused) {
  LatencyInjectionSettings s;
  s.probability = 1.5;
  EXPECT_THROW(SolveLatencyInjection{s}, std::invalid_argument);
  s.probability = 0.5;
  s.shape = 0.0;
  EXPECT_THROW(SolveLatencyInjection{s}, std::invalid_argument);
}

}  // namespace
