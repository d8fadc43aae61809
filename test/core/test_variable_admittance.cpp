// Hand-computed checks of the variable-admittance baseline (AC). All numbers use the default
// settings: M = D = 20 on every channel, D_max = 400, d_0 = 0.8 m, d_min = 0.1 m, footprint
// a = 0.45 m, b = 0.40 m, T = 0.1 s, input limit (1, 1, 1.5).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/variable_admittance.h"

namespace iwander_cbmpc {
namespace {

constexpr double kTol = 1e-12;
constexpr double kStep = 0.1;
const Eigen::Vector3d kLimit(1.0, 1.0, 1.5);

VariableAdmittance makeAc() { return VariableAdmittance({}, {}, kLimit); }

void expectMatrixNear(const Eigen::Matrix2d& actual, const Eigen::Matrix2d& expected,
                      double tol) {
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(actual(r, c), expected(r, c), tol) << "entry (" << r << ", " << c << ")";
    }
  }
}

void expectInputNear(const Input& actual, const Input& expected, double tol) {
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(actual[d], expected[d], tol) << "channel " << d;
}

Eigen::Matrix2d diag(double xx, double yy) {
  Eigen::Matrix2d m;
  m << xx, 0.0, 0.0, yy;
  return m;
}

std::string thrownMessage(const VariableAdmittanceSettings& s) {
  try {
    VariableAdmittance ac(s, {}, kLimit);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(VariableAdmittance, NoObstaclesStepIsTheExactSampledModelPerChannel) {
  const auto ac = makeAc();
  const Input v(0.2, -0.1, 0.3);
  const Wrench f(10.0, 5.0, 2.0);
  // v' = F / D + (v - F / D) exp(-T D / M) with M = D = 20, T = 0.1: F / D = (0.5, 0.25, 0.1).
  const double pole = std::exp(-0.1);
  const Input expected(0.5 + (0.2 - 0.5) * pole, 0.25 + (-0.1 - 0.25) * pole,
                       0.1 + (0.3 - 0.1) * pole);
  expectInputNear(ac.step(v, f, {}, kStep), expected, kTol);
}

TEST(VariableAdmittance, InFreeSpaceItIsTheModelOfTheCbmpcReference) {
  // The AC and the CB-MPC's admittance reference are one model, M = D = 20: over 30 periods
  // the AC follows the reference's RK4 velocity to RK4's own error (T D / M = 0.1), and after
  // 5 periods from rest it is the continuous step response F / D (1 - exp(-t D / M)).
  const auto ac = makeAc();
  Input v_ac(0.2, -0.1, 0.3);
  Input v_model = v_ac;
  const Wrench f(10.0, 5.0, 2.0);
  for (int k = 0; k < 30; ++k) {
    v_ac = ac.step(v_ac, f, {}, kStep);
    v_model = admittanceVelocity(AdmittanceSettings(), f, v_model, kStep, 1);
    expectInputNear(v_ac, v_model, 1e-6);
  }
  Input v = Input::Zero();
  for (int k = 0; k < 5; ++k) v = ac.step(v, f, {}, kStep);
  const double rise = 1.0 - std::exp(-0.5);
  expectInputNear(v, Input(0.5 * rise, 0.25 * rise, 0.1 * rise), 1e-12);
}

TEST(VariableAdmittance, SaturatedPointStraightAheadAddsFullProjection) {
  const auto ac = makeAc();
  // (0.5, 0) is 0.05 m in front of the front face: w_d = 1, p_hat = (1, 0), g_dir = 1.
  const PointList points{Point2(0.5, 0.0)};
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), points), diag(400.0, 0.0), kTol);
  // Exactly at d_min (0.55, 0) the weight is still 1.
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), {Point2(0.55, 0.0)}), diag(400.0, 0.0),
                   kTol);
}

TEST(VariableAdmittance, SaturatedStepUsesExtraDamping) {
  const auto ac = makeAc();
  // D = 20 + 400 = 420 on x: vx' = 10 / 420 + (0.5 - 10 / 420) exp(-0.1 * 420 / 20); vy stays 0.
  const Input next = ac.step(Input(0.5, 0.0, 0.0), Wrench(10.0, 0.0, 0.0), {Point2(0.5, 0.0)},
                             kStep);
  const double target = 10.0 / 420.0;
  expectInputNear(next, Input(target + (0.5 - target) * std::exp(-2.1), 0.0, 0.0), kTol);
}

// M v' = F - D v over T by RK4 with `substeps` steps: the reference for the coupled block,
// independent of the eigen-decomposition the AC uses.
Eigen::Vector2d integrateFinely(const Eigen::Matrix2d& damping, const Eigen::Vector2d& mass,
                                const Eigen::Vector2d& force, Eigen::Vector2d v) {
  constexpr int substeps = 10000;
  const double h = kStep / substeps;
  const auto rate = [&](const Eigen::Vector2d& x) -> Eigen::Vector2d {
    return (force - damping * x).cwiseQuotient(mass);
  };
  for (int i = 0; i < substeps; ++i) {
    const Eigen::Vector2d k1 = rate(v);
    const Eigen::Vector2d k2 = rate(v + 0.5 * h * k1);
    const Eigen::Vector2d k3 = rate(v + 0.5 * h * k2);
    const Eigen::Vector2d k4 = rate(v + h * k3);
    v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return v;
}

TEST(VariableAdmittance, OffAxisPointCouplesThePlanarChannels) {
  const auto ac = makeAc();
  // (0.33, 0.44) = 0.55 (0.6, 0.8): 0.04 m beside the left face, so w_d = 1. Moving along +x
  // gives g_dir = 0.6, alpha = 240 and dD = 240 [[0.36, 0.48], [0.48, 0.64]].
  const PointList points{Point2(0.33, 0.44)};
  Eigen::Matrix2d expected;
  expected << 86.4, 115.2, 115.2, 153.6;
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), points), expected, 1e-9);

  // D = 20 I + dD held over the period, no push: the fine integration of M v' = -D v.
  // The coupling steers away from the point (vy' < 0).
  const Eigen::Matrix2d damping = Eigen::Matrix2d::Identity() * 20.0 + expected;
  const Eigen::Vector2d reference =
      integrateFinely(damping, Eigen::Vector2d(20.0, 20.0), Eigen::Vector2d::Zero(),
                      Eigen::Vector2d(0.5, 0.0));
  const Input next = ac.step(Input(0.5, 0.0, 0.0), Wrench::Zero(), points, kStep);
  expectInputNear(next, Input(reference.x(), reference.y(), 0.0), 1e-12);
  EXPECT_LT(next.y(), -0.01);

  // With a push, unequal masses and another heading of the point.
  VariableAdmittanceSettings s;
  s.admittance.mass = Eigen::Vector3d(15.0, 35.0, 20.0);
  const VariableAdmittance heavy_sideways(s, {}, kLimit);
  const Input v0(0.4, 0.2, 0.0);
  const PointList corner{Point2(0.5, 0.45)};
  const Eigen::Matrix2d extra = heavy_sideways.extraDamping(v0, corner);
  EXPECT_GT(extra.norm(), 10.0);
  const Eigen::Matrix2d total = Eigen::Matrix2d::Identity() * 20.0 + extra;
  const Eigen::Vector2d v = integrateFinely(total, Eigen::Vector2d(15.0, 35.0),
                                            Eigen::Vector2d(12.0, -3.0), v0.head<2>());
  const Input pushed = heavy_sideways.step(v0, Wrench(12.0, -3.0, 0.0), corner, kStep);
  expectInputNear(pushed, Input(v.x(), v.y(), 0.0), 1e-12);
}

TEST(VariableAdmittance, StableAndWithoutOvershootForAnyDamping) {
  // T D / M up to 2000: every step lands between the current velocity and F / D, the exact
  // model's property (explicit Euler overshoots and diverges beyond T D / M = 2).
  for (const double extra : {0.0, 400.0, 4000.0, 4.0e5}) {
    VariableAdmittanceSettings s;
    s.max_extra_damping = extra;
    const VariableAdmittance ac(s, {}, kLimit);
    Input v(0.9, 0.0, 0.0);
    const double target = 10.0 / (20.0 + extra);
    for (int k = 0; k < 20; ++k) {
      const Input next = ac.step(v, Wrench(10.0, 0.0, 0.0), {Point2(0.5, 0.0)}, kStep);
      EXPECT_LE(next.x(), v.x() + 1e-15) << "extra damping " << extra << ", step " << k;
      EXPECT_GE(next.x(), target - 1e-15) << "extra damping " << extra;
      v = next;
    }
  }
}

TEST(VariableAdmittance, ContributionsOfSeveralPointsAdd) {
  const auto ac = makeAc();
  const PointList points{Point2(0.5, 0.0), Point2(0.33, 0.44)};
  Eigen::Matrix2d expected;
  expected << 486.4, 115.2, 115.2, 153.6;
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), points), expected, 1e-9);
}

TEST(VariableAdmittance, PointsOfOneObstacleAddOneTermFromTheNearest) {
  // (0.5, 0) and (0.6, 0.1) are 0.141 m apart, within the default 0.2 m gap: one obstacle,
  // whose point nearest the footprint is (0.5, 0) (clearance 0.05 m against 0.15 m).
  const PointList points{Point2(0.6, 0.1), Point2(0.5, 0.0)};
  expectMatrixNear(makeAc().extraDamping(Input(0.5, 0.0, 0.0), points), diag(400.0, 0.0), kTol);

  // With a zero gap every point is its own obstacle and the terms add. (0.6, 0.1): clearance
  // 0.15 m, w_d = 0.65 / 0.7, p_hat = (0.6, 0.1) / 0.6083, g_dir = 0.9864, alpha = 366.38.
  VariableAdmittanceSettings per_point;
  per_point.obstacle_cluster_gap = 0.0;
  const VariableAdmittance ac(per_point, {}, kLimit);
  Eigen::Matrix2d expected;
  expected << 756.47286204899, 59.41214367483, 59.41214367483, 9.90202394581;
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), points), expected, 1e-9);
}

TEST(VariableAdmittance, ObstaclesLinkThroughChainsOfClosePoints) {
  // 0.151 m and 0.153 m between neighbours, 0.30 m between the ends: single linkage makes one
  // obstacle, and its nearest point is the middle one (clearance 0.05 m against 0.07, 0.08).
  const PointList points{Point2(0.52, 0.0), Point2(0.53, 0.30), Point2(0.5, 0.15)};
  // p_hat = (0.5, 0.15) / 0.52202, g_dir = 0.95783, alpha = 383.13.
  Eigen::Matrix2d expected;
  expected << 351.49588448483, 105.44876534545, 105.44876534545, 31.63462960363;
  expectMatrixNear(makeAc().extraDamping(Input(0.5, 0.0, 0.0), points), expected, 1e-9);
}

TEST(VariableAdmittance, PointBehindAddsNothing) {
  const auto ac = makeAc();
  // Behind the back face at 0.05 m: g_dir = max(0, -1) = 0.
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), {Point2(-0.5, 0.0)}), diag(0.0, 0.0),
                   kTol);
  // Beside the walker (perpendicular to the motion): g_dir = 0 as well.
  expectMatrixNear(ac.extraDamping(Input(0.5, 0.0, 0.0), {Point2(0.0, 0.45)}), diag(0.0, 0.0),
                   kTol);
}

TEST(VariableAdmittance, HalfwayPointGivesHalfDmaxTimesDirectionGain) {
  const auto ac = makeAc();
  // Clearance 0.45 m = (d_min + d_0) / 2, so w_d = (0.8 - 0.45) / 0.7 = 0.5. The velocity
  // (0.3, 0.4) has u_hat = (0.6, 0.8).
  const Input v(0.3, 0.4, 0.0);
  // Ahead of the front face: p_hat = (1, 0), g_dir = 0.6, alpha = 400 * 0.5 * 0.6 = 120.
  expectMatrixNear(ac.extraDamping(v, {Point2(0.9, 0.0)}), diag(120.0, 0.0), 1e-9);
  // Beside the left face: p_hat = (0, 1), g_dir = 0.8, alpha = 160.
  expectMatrixNear(ac.extraDamping(v, {Point2(0.0, 0.85)}), diag(0.0, 160.0), 1e-9);
}

TEST(VariableAdmittance, PointAtOrBeyondActivationDistanceAddsNothing) {
  const auto ac = makeAc();
  const Input v(0.5, 0.0, 0.0);
  expectMatrixNear(ac.extraDamping(v, {Point2(1.25, 0.0)}), diag(0.0, 0.0), kTol);  // d = d_0
  expectMatrixNear(ac.extraDamping(v, {Point2(2.0, 0.0)}), diag(0.0, 0.0), kTol);
  // Just inside d_0 the weight is small but not zero: w_d = 0.01 / 0.7.
  expectMatrixNear(ac.extraDamping(v, {Point2(1.24, 0.0)}), diag(400.0 * 0.01 / 0.7, 0.0), 1e-9);
}

TEST(VariableAdmittance, AtRestAddsNothing) {
  const auto ac = makeAc();
  const PointList points{Point2(0.5, 0.0)};
  expectMatrixNear(ac.extraDamping(Input::Zero(), points), diag(0.0, 0.0), kTol);
  // Below the 1e-6 m/s rest threshold; a pure rotation is at rest for the planar rule too.
  expectMatrixNear(ac.extraDamping(Input(5e-7, 0.0, 0.0), points), diag(0.0, 0.0), kTol);
  expectMatrixNear(ac.extraDamping(Input(0.0, 0.0, 1.0), points), diag(0.0, 0.0), kTol);
  // Starting from rest the first step therefore uses only the nominal damping:
  // vx' = (10 / 20) (1 - exp(-0.1)).
  expectInputNear(ac.step(Input::Zero(), Wrench(10.0, 0.0, 0.0), points, kStep),
                  Input(0.5 * -std::expm1(-0.1), 0.0, 0.0), kTol);
}

TEST(VariableAdmittance, PersistentPushTowardPointAheadIsSlowed) {
  const auto ac = makeAc();
  const Wrench push(15.0, 0.0, 0.0);
  const PointList ahead{Point2(0.5, 0.0)};
  Input free_v = Input::Zero();
  Input blocked_v = Input::Zero();
  // The free channel contracts by exp(-0.1) per step: 400 steps leave an error below 1e-16.
  for (int k = 0; k < 400; ++k) {
    free_v = ac.step(free_v, push, {}, kStep);
    blocked_v = ac.step(blocked_v, push, ahead, kStep);
  }
  // Steady states F / D: 15 / 20 without the point, 15 / (20 + 400) with it.
  EXPECT_NEAR(free_v.x(), 0.75, 1e-9);
  EXPECT_NEAR(blocked_v.x(), 15.0 / 420.0, 1e-9);
  EXPECT_LT(blocked_v.x(), free_v.x());
  EXPECT_GT(blocked_v.x(), 0.0);  // damped, not stopped: the AC cannot guarantee safety
}

TEST(VariableAdmittance, InvalidSettingsThrow) {
  VariableAdmittanceSettings equal_distances;
  equal_distances.activation_distance = 0.1;
  equal_distances.saturation_distance = 0.1;
  const std::string equal_msg = thrownMessage(equal_distances);
  EXPECT_NE(equal_msg.find("activation_distance"), std::string::npos) << equal_msg;
  EXPECT_EQ(equal_msg, describe(validate(equal_distances)));

  VariableAdmittanceSettings inverted;
  inverted.activation_distance = 0.05;
  EXPECT_NE(thrownMessage(inverted).find("activation_distance"), std::string::npos);

  VariableAdmittanceSettings negative_dmax;
  negative_dmax.max_extra_damping = -1.0;
  EXPECT_NE(thrownMessage(negative_dmax).find("max_extra_damping"), std::string::npos);

  VariableAdmittanceSettings negative_gap;
  negative_gap.obstacle_cluster_gap = -0.1;
  EXPECT_NE(thrownMessage(negative_gap).find("obstacle_cluster_gap"), std::string::npos);

  VariableAdmittanceSettings nan_mass;
  nan_mass.admittance.mass[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(thrownMessage(nan_mass).find("admittance.mass[1]"), std::string::npos);

  const VariableAdmittanceSettings ok;
  EXPECT_THROW(VariableAdmittance(ok, {}, Eigen::Vector3d(1.0, 0.0, 1.0)), std::invalid_argument);
  FootprintSettings flat;
  flat.half_width = 0.0;
  EXPECT_THROW(VariableAdmittance(ok, flat, kLimit), std::invalid_argument);
  EXPECT_NO_THROW(VariableAdmittance(ok, {}, kLimit));
}

TEST(VariableAdmittance, NonFiniteInputGivesZeroCommand) {
  const auto ac = makeAc();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Input v(0.5, 0.2, 0.1);
  const Wrench f(10.0, 0.0, 0.0);
  expectInputNear(ac.step(v, Wrench(nan, 0.0, 0.0), {}, kStep), Input::Zero(), 0.0);
  expectInputNear(ac.step(v, Wrench(0.0, 0.0, inf), {}, kStep), Input::Zero(), 0.0);
  expectInputNear(ac.step(Input(0.0, nan, 0.0), f, {}, kStep), Input::Zero(), 0.0);
  expectInputNear(ac.step(v, f, {Point2(nan, 1.0)}, kStep), Input::Zero(), 0.0);
  expectInputNear(ac.step(v, f, {}, nan), Input::Zero(), 0.0);
}

TEST(VariableAdmittance, CommandIsClippedToInputLimit) {
  const auto ac = makeAc();
  // Unclipped: (1000 / 20) (1 - exp(-0.1)) = 4.76 on each channel, far beyond (1, 1, 1.5).
  const Input next = ac.step(Input::Zero(), Wrench(1000.0, -1000.0, 1000.0), {}, kStep);
  expectInputNear(next, Input(1.0, -1.0, 1.5), kTol);
  // A channel inside its limit is left alone: vy' = (2 / 20) (1 - exp(-0.1)).
  const Input mixed = ac.step(Input::Zero(), Wrench(1000.0, 2.0, -1000.0), {}, kStep);
  expectInputNear(mixed, Input(1.0, 0.1 * -std::expm1(-0.1), -1.5), kTol);
}

}  // namespace
}  // namespace iwander_cbmpc
