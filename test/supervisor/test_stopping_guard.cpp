// The stopping guard against hand-computed stops: how much of a command the base can take and
// still stop short of a point, and that it leaves alone what cannot bring anything closer.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/supervisor/stopping_guard.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::supervisor;

// Travel of "v for one period, then v - k T a for k = 1, 2, ... until rest", each held for T:
// straight motion, by hand.
double stoppingTravel(double v, double step_s, double decel) {
  double d = v * step_s;
  for (int k = 1; v - k * step_s * decel > 0.0; ++k) d += (v - k * step_s * decel) * step_s;
  return d;
}

// A wall straight ahead: points across the front face, `gap` beyond it.
PointList wallAhead(const CbmpcSettings& s, double gap) {
  PointList wall;
  for (double y = -0.6; y <= 0.6 + 1e-9; y += 0.05) {
    wall.emplace_back(s.footprint.half_length + gap, y);
  }
  return wall;
}

TEST(StoppingGuard, StoppingTravelByHand) {
  // 1 m/s, T = 0.1 s, 1 m/s^2: 0.1 + 0.1 (0.9 + 0.8 + ... + 0.1) = 0.55 m.
  EXPECT_NEAR(stoppingTravel(1.0, 0.1, 1.0), 0.55, 1e-12);
  EXPECT_NEAR(stoppingTravel(0.5, 0.1, 1.0), 0.05 + 0.1 * (0.4 + 0.3 + 0.2 + 0.1), 1e-12);
}

TEST(StoppingGuard, WithoutPointsOrFarFromThemTheCommandPasses) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  const Input u(1.0, 0.0, 0.0);
  EXPECT_EQ(guard.stoppableFraction({}, u), 1.0);
  // 0.55 m of travel and the 1 cm margin fit in front of a wall 0.57 m ahead.
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.57), u), 1.0);
}

TEST(StoppingGuard, AWallInsideTheStoppingDistanceScalesTheCommandToTheStoppableSpeed) {
  CbmpcSettings s;
  const double T = s.ocp.step_s;
  const double a = s.braking.deceleration.x();
  StoppingGuard guard(s);
  for (const double gap : {0.30, 0.15, 0.06}) {
    const double room = gap - s.ocp.safety_margin;
    const double f = guard.stoppableFraction(wallAhead(s, gap), Input(1.0, 0.0, 0.0));
    ASSERT_LT(f, 1.0) << gap;
    // The fraction stops within the room, and one bisection step more would not.
    EXPECT_LE(stoppingTravel(f, T, a), room + 2e-4) << gap;
    EXPECT_GT(stoppingTravel(f + 1.0 / (1 << StoppingGuard::kBisections), T, a), room) << gap;
  }
}

TEST(StoppingGuard, MotionAlongAWallBesideOrAwayFromAPointIsLeftAlone) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  PointList beside;  // 2 cm right of the right face, along the whole footprint and beyond
  for (double x = -1.0; x <= 1.0 + 1e-9; x += 0.05) beside.emplace_back(x, -(s.footprint.half_width + 0.02));
  EXPECT_EQ(guard.stoppableFraction(beside, Input(1.0, 0.0, 0.0)), 1.0);
  EXPECT_EQ(guard.stoppableFraction(beside, Input(-1.0, 0.3, 0.0)), 1.0);
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.05), Input(-0.8, 0.0, 0.0)), 1.0);
}

TEST(StoppingGuard, TurningTheFrontFaceIntoAPointIsScaledToo) {
  // A point 3 cm ahead of the left half of the front face, (hl + 0.03, 0.2). Turning right
  // (z < 0) moves it, in the body frame, to smaller x: at 0.13 rad it reaches the face, and the
  // stop from 1.5 rad/s (2 rad/s^2) turns 0.15 + 0.1 (1.3 + 1.1 + ... + 0.1) = 0.64 rad.
  // Turning left moves it away.
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList ahead_left{Point2(s.footprint.half_length + 0.03, 0.2)};
  const double f = guard.stoppableFraction(ahead_left, Input(0.0, 0.0, -1.5));
  EXPECT_LT(f, 1.0);
  EXPECT_GT(f, 0.0);
  EXPECT_EQ(guard.stoppableFraction(ahead_left, Input(0.0, 0.0, 1.5)), 1.0);
}

TEST(StoppingGuard, APointInsideTheMarginAllowsNoApproachAndANonFiniteCommandNothing) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList touching = wallAhead(s, 0.004);  // below the 1 cm margin: its floor is 4 mm
  EXPECT_EQ(guard.stoppableFraction(touching, Input(0.3, 0.0, 0.0)), 0.0);
  EXPECT_EQ(guard.stoppableFraction(touching, Input(-0.3, 0.0, 0.0)), 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(guard.stoppableFraction({}, Input(nan, 0.0, 0.0)), 0.0);
}

}  // namespace
