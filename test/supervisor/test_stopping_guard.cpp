// The stopping guard against hand-computed stops: how much of a command the base can take and
// still stop short of a point, and that it leaves alone what cannot bring anything closer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <random>
#include <limits>
#include <utility>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/supervisor/stopping_guard.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::supervisor;

// Travel of a base cruising at v that holds v for one period and then decelerates at a to
// rest: straight motion, by hand.
double stoppingTravel(double v, double step_s, double decel) {
  return v * step_s + v * v / (2.0 * decel);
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
  // 1 m/s, T = 0.1 s, 1 m/s^2: 0.1 + 0.5 = 0.6 m.
  EXPECT_NEAR(stoppingTravel(1.0, 0.1, 1.0), 0.6, 1e-12);
  EXPECT_NEAR(stoppingTravel(0.5, 0.1, 1.0), 0.05 + 0.125, 1e-12);
}

TEST(StoppingGuard, WithoutPointsOrFarFromThemTheCommandPasses) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  const Input u(1.0, 0.0, 0.0);
  EXPECT_EQ(guard.stoppableFraction({}, u, u), 1.0);
  // 0.6 m of travel and the 1 cm margin fit in front of a wall 0.62 m ahead.
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.62), u, u), 1.0);
}

// Travel of a base at v0 asked for c (|c - v0| <= a T, straight motion): it ramps to c at a,
// holds c for the rest of the period, then decelerates at a to rest. By hand.
double travelFrom(double v0, double c, double step_s, double decel) {
  const double ramp = std::abs(c - v0) / decel;
  return 0.5 * (v0 + c) * ramp + c * (step_s - ramp) + c * c / (2.0 * decel);
}

TEST(StoppingGuard, AWallInsideTheStoppingDistanceScalesTheCommandToTheStoppableSpeed) {
  CbmpcSettings s;
  const double T = s.ocp.step_s;
  const double a = s.braking.deceleration.x();
  StoppingGuard guard(s);
  const Input u(1.0, 0.0, 0.0);
  const double step = 1.0 / (1 << StoppingGuard::kBisections);
  // (speed now, gap): each too short for the speed the period's ramp toward u would reach.
  for (const auto& [v0, gap] : {std::pair<double, double>{0.3, 0.12}, {0.5, 0.20}, {0.5, 0.16}}) {
    {
      const double room = gap - s.ocp.safety_margin;
      const double f = guard.stoppableFraction(wallAhead(s, gap), Input(v0, 0.0, 0.0), u);
      ASSERT_LT(f, 1.0) << v0 << " " << gap;
      ASSERT_GE(f, v0 - a * T) << v0 << " " << gap;  // within one period's ramp of v0
      // The fraction stops within the room, and one bisection step more would not.
      EXPECT_LE(travelFrom(v0, f, T, a), room + 1e-9) << v0 << " " << gap;
      EXPECT_GT(travelFrom(v0, f + step, T, a), room) << v0 << " " << gap;
    }
  }
}

TEST(StoppingGuard, MotionAlongAWallBesideOrAwayFromAPointIsLeftAlone) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  PointList beside;  // 2 cm right of the right face, along the whole footprint and beyond
  for (double x = -1.0; x <= 1.0 + 1e-9; x += 0.05) beside.emplace_back(x, -(s.footprint.half_width + 0.02));
  const Input along(1.0, 0.0, 0.0), away(-1.0, 0.3, 0.0), back(-0.8, 0.0, 0.0);
  EXPECT_EQ(guard.stoppableFraction(beside, along, along), 1.0);
  EXPECT_EQ(guard.stoppableFraction(beside, away, away), 1.0);
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.05), back, back), 1.0);
}

TEST(StoppingGuard, TurningTheFrontFaceIntoAPointIsScaledToo) {
  // A point 3 cm ahead of the left half of the front face, (hl + 0.03, 0.2). Turning right
  // (z < 0) moves it, in the body frame, to smaller x: at 0.13 rad it reaches the face. From
  // -0.6 rad/s (2 rad/s^2), going on to -1.5 rad/s turns 0.07 + 0.8^2 / 4 = 0.23 rad and more;
  // asking for 0 turns 0.05 + 0.4^2 / 4 = 0.09 rad. Turning left moves the point away.
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList ahead_left{Point2(s.footprint.half_length + 0.03, 0.2)};
  const double f = guard.stoppableFraction(ahead_left, Input(0.0, 0.0, -0.6), Input(0.0, 0.0, -1.5));
  EXPECT_LT(f, 1.0);
  EXPECT_GT(f, 0.0);
  EXPECT_EQ(guard.stoppableFraction(ahead_left, Input(0.0, 0.0, 0.6), Input(0.0, 0.0, 1.5)), 1.0);
}

TEST(StoppingGuard, APointInsideTheMarginAllowsNoApproachAndANonFiniteCommandNothing) {
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList touching = wallAhead(s, 0.004);  // below the 1 cm margin: its floor is 4 mm
  EXPECT_EQ(guard.stoppableFraction(touching, Input::Zero(), Input(0.3, 0.0, 0.0)), 0.0);
  EXPECT_EQ(guard.stoppableFraction(touching, Input::Zero(), Input(-0.3, 0.0, 0.0)), 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(guard.stoppableFraction({}, Input::Zero(), Input(nan, 0.0, 0.0)), 0.0);
  EXPECT_EQ(guard.stoppableFraction({}, Input(nan, 0.0, 0.0), Input::Zero()), 0.0);
}

TEST(StoppingGuard, TurningAwayFromAPointAtItsFloorIsLeftAlone) {
  // A point 5 mm ahead of the left half of the front face, (hl + 0.005, 0.3): its barrier is
  // its floor. Turning left (z > 0) moves it to larger x in the body frame, away from the
  // face, from the first instant on; the arc's offset from each substep's chord is zero at the
  // substep's ends, where the pose is exact, so it cannot put the point below its floor there.
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList ahead_left{Point2(s.footprint.half_length + 0.005, 0.3)};
  EXPECT_EQ(guard.stoppableFraction(ahead_left, Input::Zero(), Input(0.0, 0.0, 0.5)), 1.0);
  EXPECT_EQ(guard.stoppableFraction(ahead_left, Input::Zero(), Input(-0.1, 0.0, 0.3)), 1.0);
  EXPECT_EQ(guard.stoppableFraction(ahead_left, Input::Zero(), Input(0.0, 0.0, -0.5)), 0.0);
  // Backing and turning away from a box's corner 7.4 mm ahead of the front-left corner, 4 mm
  // beside its line (a clutter episode of the campaign): both face values grow.
  const PointList box_corner{Point2(s.footprint.half_length + 0.0074, s.footprint.half_width + 0.004)};
  EXPECT_EQ(guard.stoppableFraction(box_corner, Input::Zero(), Input(-0.0585, -0.0103, 0.0328)),
            1.0);
}

// The guard's rollout integrated finely (1e-5 s): each channel ramps from `from` toward
// `command` at its limit for one period, then falls to rest at its limit. The lowest margin
// barrier - floor of `p` along it, floor min(h_0, safety_margin).
double finestMargin(const CbmpcSettings& s, const Point2& p, const Input& from,
                    const Input& command) {
  const FootprintCbf cbf(s.footprint);
  const double floor = restFloor(cbf, p, s.ocp);
  const Eigen::Vector3d& a = s.braking.deceleration;
  const double dt = 1e-5;
  Input v = from;
  State x = State::Zero();
  double lowest = cbf.barrier(p) - floor;
  for (double t = 0.0; t < 20.0; t += dt) {
    bool moving = false;
    for (int d = 0; d < 3; ++d) {
      const double target = t < s.ocp.step_s ? command[d] : 0.0;
      const double change = std::clamp(target - v[d], -a[d] * dt, a[d] * dt);
      v[d] += change;
      moving = moving || v[d] != 0.0 || target != 0.0;
    }
    const double c = std::cos(x.z() + 0.5 * dt * v.z());
    const double sn = std::sin(x.z() + 0.5 * dt * v.z());
    x += dt * State(c * v.x() - sn * v.y(), sn * v.x() + c * v.y(), v.z());
    lowest = std::min(lowest, cbf.barrier(FootprintCbf::bodyFramePoint(x, p)) - floor);
    if (!moving && t > s.ocp.step_s) break;
  }
  return lowest;
}

TEST(StoppingGuard, WhatItPassesKeepsTheFloorAlongAFineRollout) {
  // Random points within 6 cm of the footprint, random velocities and commands (turning up to
  // 1.5 rad/s): whenever the guard passes the whole command, the finely integrated rollout
  // keeps the point at its floor, up to the guard's own pose error: its substeps move by the
  // mean velocity at the midpoint heading, exact for a constant twist and off by microns
  // while a channel ramps and the base turns (1.7 um at worst here; 5 um allowed).
  CbmpcSettings s;
  StoppingGuard guard(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const FootprintCbf cbf(s.footprint);
  int passed = 0;
  int cut = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    Point2 p;
    do {
      p = Point2(0.55 * unit(rng), 0.5 * unit(rng));
    } while (!(cbf.barrier(p) > 0.0 && cbf.clearance(p) < 0.06));
    const Input from(0.3 * unit(rng), 0.3 * unit(rng), 0.8 * unit(rng));
    const Input command(0.4 * unit(rng), 0.4 * unit(rng), 1.5 * unit(rng));
    if (guard.stoppableFraction(PointList{p}, from, command) == 1.0) {
      ++passed;
      const double margin = finestMargin(s, p, from, command);
      worst = std::min(worst, margin);
      EXPECT_GE(margin, -5e-6)
          << "point (" << p.x() << ", " << p.y() << "), from " << from.transpose()
          << ", command " << command.transpose();
    } else {
      ++cut;
    }
  }
  // Both kinds of case occur, so the check above is not empty.
  EXPECT_GT(passed, 40);
  EXPECT_GT(cut, 40);
  std::printf("fine rollout: %d passed, %d cut, worst margin %.3g m\n", passed, cut, worst);
}

TEST(StoppingGuard, ACornerSweptThroughAPointBetweenSubstepsIsCaught) {
  // A point beside the front-left corner, 5 mm ahead of the front face and 12.5 mm inside the
  // left face's line: (hl + 0.005, hw - 0.0125), h = 5 mm (its floor). Moving (0.7, -0.7) m/s
  // the point moves by (-d, +d) in the body frame: at the first substep's end (d = 17.5 mm) h
  // is 5 mm again (the left face), but halfway (d = 8.75 mm) the corner is past the point,
  // h = -3.75 mm. Sampled only at the substeps' ends this would pass.
  CbmpcSettings s;
  StoppingGuard guard(s);
  const PointList corner_point{Point2(s.footprint.half_length + 0.005, s.footprint.half_width - 0.0125)};
  const Input diagonal(0.7, -0.7, 0.0);
  EXPECT_LT(guard.stoppableFraction(corner_point, diagonal, diagonal), 1.0);
}

TEST(StoppingGuard, TheBaseAlreadyMovingCountsNotOnlyTheCommand) {
  // Cruising at 0.8 m/s toward a wall 0.3 m ahead: even a command of 0 leaves the base, at
  // 1 m/s^2, 0.8 x 0.1 - 0.1^2 / 2 + 0.7^2 / 2 = 0.32 m of travel: nothing keeps the floor.
  // From rest the same command of 0.8 m/s is fine: the base reaches 0.1 m/s in the period.
  CbmpcSettings s;
  StoppingGuard guard(s);
  const Input u(0.8, 0.0, 0.0);
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.30), u, u), 0.0);
  EXPECT_EQ(guard.stoppableFraction(wallAhead(s, 0.30), Input::Zero(), u), 1.0);
}

}  // namespace
