// The effort and jerk terms' steady state, derived and checked. Along one axis in free space
// (x at heading 0, or yaw alone) the OCP is the linear least-squares problem
//   min_u  sum_{k=1..N} Q (T sum_{m<k} u_m - r_k)^2 + R sum_k (u_k - e u_ref_k)^2
//          + K / T^4 sum_k (d_k - 2 d_{k-1} + d_{k-2})^2,   d_k = u_k - f u_ref_k,
//   u_{-1} = u_{-2} = v,  u_ref_{-1} = u_ref_{-2} = v,
// with r the admittance reference from the measured velocity v under the wrench F, u_ref its
// own inputs (ocp_model.h), e, f = 0 (absolute) or 1 (reference_deviation). With x = T S u
// (S lower-triangular ones) and the jerk D2 (u - f u_ref) + (1 - f) c v, c = (-1, 1, 0, ...),
// the minimiser solves H u = Q T S^T r + R e u_ref + (K / T^4) (f D2^T D2 u_ref
// - (1 - f) D2^T c v), H = Q T^2 S^T S + R I + (K / T^4) D2^T D2. Its first input is linear in
// (v, F): u_0 = a v + b F. The closed loop settles where u_0 = v, so
//   v_ss = b F / (1 - a),   effective damping D_eff = F / v_ss = (1 - a) / b.
// With e = 1 the fixed point is u = u_ref = F / D (no tracking error, no effort deviation, no
// jerk at constant velocity), so D_eff = D exactly whatever f; with e = f = 1 the minimiser is
// u = u_ref at every v, so the walker also accelerates with its model (a step of the wrench is
// followed without lag). The test computes a and b from the formula (Eigen, nothing of the
// solver) and checks each form against the controller in closed loop.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/ocp_model.h"

namespace {

using namespace iwander_cbmpc;

// The first input of the unconstrained minimiser along `axis` for measured velocity v and
// wrench f (the other axes at rest).
double firstInput(const CbmpcSettings& s, int axis, double v, double f) {
  const int n = s.ocp.horizon_steps;
  const double t = s.ocp.step_s;
  const double q = s.ocp.weight_tracking[axis];
  const double r = s.ocp.weight_effort[axis];
  const double k = s.ocp.weight_jerk[axis];
  Input v0 = Input::Zero();
  v0[axis] = v;
  Wrench w = Wrench::Zero();
  w[axis] = f;
  StateTrajectory ref;
  InputSequence velocities;
  admittanceReference(s.admittance, w, v0, t, n, ref, &velocities);
  InputSequence u_ref;
  // The controller's reference: RK4 poses for the literal terms, u_ref's rollout otherwise.
  if (s.ocp.effort_term == InputPenalty::kReferenceDeviation ||
      s.ocp.jerk_term == InputPenalty::kReferenceDeviation) {
    referenceInputs(velocities, t, u_ref, ref);
  } else {
    StateTrajectory unused;
    referenceInputs(velocities, t, u_ref, unused);
  }
  const double e = s.ocp.effort_term == InputPenalty::kReferenceDeviation ? 1.0 : 0.0;
  const double fj = s.ocp.jerk_term == InputPenalty::kReferenceDeviation ? 1.0 : 0.0;
  // x = T S u (S lower-triangular ones); jerk = D2 u + c v.
  const Eigen::MatrixXd lower = Eigen::MatrixXd::Ones(n, n).triangularView<Eigen::Lower>();
  Eigen::MatrixXd d2 = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    d2(i, i) = 1.0;
    if (i >= 1) d2(i, i - 1) = -2.0;
    if (i >= 2) d2(i, i - 2) = 1.0;
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  c(0) = -1.0;  // u_0 - 2 v + v
  if (n > 1) c(1) = 1.0;  // u_1 - 2 u_0 + v
  Eigen::VectorXd rk(n), uref(n);
  for (int i = 0; i < n; ++i) {
    rk(i) = ref[i + 1][axis];
    uref(i) = u_ref[i][axis];
  }
  const double kj = k / std::pow(t, 4);
  const Eigen::MatrixXd h = q * t * t * lower.transpose() * lower +
                            r * Eigen::MatrixXd::Identity(n, n) + kj * d2.transpose() * d2;
  const Eigen::VectorXd g = q * t * lower.transpose() * rk + r * e * uref +
                            kj * (fj * d2.transpose() * d2 * uref - (1.0 - fj) * d2.transpose() * c * v);
  return h.ldlt().solve(g)(0);
}

double derivedDamping(const CbmpcSettings& s, int axis) {
  const double b = firstInput(s, axis, 0.0, 1.0);
  const double a = firstInput(s, axis, 1.0, 0.0);
  return (1.0 - a) / b;
}

// The controller in closed loop with an ideal base (the measured velocity is the last command).
double closedLoopSpeed(const CbmpcSettings& s, int axis, double f) {
  CbmpcController controller(s);
  StepInput in;
  in.wrench[axis] = f;
  for (int k = 0; k < 300; ++k) {
    const StepResult& r = controller.step(in);
    EXPECT_NE(r.outcome, StepOutcome::kFallback) << r.message;
    in.velocity = r.command;
  }
  return in.velocity[axis];
}

CbmpcSettings settingsWith(InputPenalty effort, InputPenalty jerk) {
  CbmpcSettings s;
  s.ocp.effort_term = effort;
  s.ocp.jerk_term = jerk;
  s.solver.max_solve_time_s = 2.0;
  return s;
}

// The forms compared in docs/transparency.md: (effort term, jerk term).
const std::pair<InputPenalty, InputPenalty> kForms[] = {
    {InputPenalty::kReferenceDeviation, InputPenalty::kReferenceDeviation},
    {InputPenalty::kReferenceDeviation, InputPenalty::kAbsolute},
    {InputPenalty::kAbsolute, InputPenalty::kAbsolute}};

TEST(InputPenalty, TheDefaultsAreTheTransparentForms) {
  const CbmpcSettings s;
  EXPECT_EQ(s.ocp.effort_term, InputPenalty::kReferenceDeviation);
  EXPECT_EQ(s.ocp.jerk_term, InputPenalty::kReferenceDeviation);
}

TEST(InputPenalty, ReferenceDeviationIsExactlyTheAdmittanceDamping) {
  for (InputPenalty jerk : {InputPenalty::kReferenceDeviation, InputPenalty::kAbsolute}) {
    const CbmpcSettings s = settingsWith(InputPenalty::kReferenceDeviation, jerk);
    for (int axis : {0, 2}) {
      EXPECT_NEAR(derivedDamping(s, axis), s.admittance.damping[axis],
                  1e-9 * s.admittance.damping[axis])
          << "axis " << axis << " jerk " << toString(jerk);
    }
  }
}

TEST(InputPenalty, BothDeviationTermsCommandTheModelsNextVelocity) {
  // With both terms on the deviation, u_0 = a v + b F is u_ref_0, the velocity the model
  // reaches at the end of the step (b, and a = 1 - D b): the walker accelerates exactly like
  // its model. The R-only form accelerates far more slowly: the plain jerk term holds u_0 near
  // the applied v.
  const CbmpcSettings both =
      settingsWith(InputPenalty::kReferenceDeviation, InputPenalty::kReferenceDeviation);
  const CbmpcSettings r_only =
      settingsWith(InputPenalty::kReferenceDeviation, InputPenalty::kAbsolute);
  for (int axis : {0, 2}) {
    Wrench w = Wrench::Zero();
    w[axis] = 1.0;
    const double model_b =
        admittanceVelocity(both.admittance, w, Input::Zero(), both.ocp.step_s, 1)[axis];
    const double b = firstInput(both, axis, 0.0, 1.0);
    const double a = firstInput(both, axis, 1.0, 0.0);
    EXPECT_NEAR(b, model_b, 1e-9 * model_b) << "axis " << axis;
    EXPECT_NEAR(a, 1.0 - both.admittance.damping[axis] * model_b, 1e-9)
        << "axis " << axis;
    EXPECT_LT(firstInput(r_only, axis, 0.0, 1.0), 0.7 * model_b) << "axis " << axis;
  }
}

TEST(InputPenalty, AbsoluteMakesTheWalkerHeavierThanItsModel) {
  // Table II's weights: the derived steady state is about 0.4 of F / D (the walker 2.5 times as
  // heavy in translation, about 2 times in yaw).
  const CbmpcSettings s = settingsWith(InputPenalty::kAbsolute, InputPenalty::kAbsolute);
  const double dx = derivedDamping(s, 0);
  const double dyaw = derivedDamping(s, 2);
  EXPECT_GT(dx / s.admittance.damping.x(), 2.0);
  EXPECT_LT(dx / s.admittance.damping.x(), 3.0);
  EXPECT_GT(dyaw / s.admittance.damping.z(), 1.5);
  EXPECT_LT(dyaw / s.admittance.damping.z(), 2.5);
}

TEST(InputPenalty, ClosedLoopSettlesWhereTheDerivationSays) {
  // 10 N (0.5 m/s for the model) and 2 N m (0.1 rad/s): inside the input limits, so the
  // unconstrained derivation applies.
  for (const auto& [effort, jerk] : kForms) {
    const CbmpcSettings s = settingsWith(effort, jerk);
    const double fx = 10.0;
    const double tz = 2.0;
    EXPECT_NEAR(closedLoopSpeed(s, 0, fx), fx / derivedDamping(s, 0),
                2e-3 * fx / s.admittance.damping.x())
        << toString(effort) << "/" << toString(jerk);
    EXPECT_NEAR(closedLoopSpeed(s, 2, tz), tz / derivedDamping(s, 2),
                2e-3 * tz / s.admittance.damping.z())
        << toString(effort) << "/" << toString(jerk);
  }
}

TEST(InputPenalty, PushedAtAWallTheWalkerApproachesAndHoldsNeverBacksAway) {
  // A wall 1.05 m ahead of the front face, the user pushing 30 N at it for 10 s, an ideal base.
  // Each form must approach, settle at the safety margin and never command a step backward
  // against the push (a jerk term that carried past deviations over as a trend did: the walker
  // went 0.30 m backward).
  for (const auto& [effort, jerk] : kForms) {
    const CbmpcSettings s = settingsWith(effort, jerk);
    CbmpcController controller(s);
    StepInput in;
    in.wrench = Wrench(30.0, 0.0, 0.0);
    const double wall_x = 1.5;
    double x = 0.0;
    double min_command = 0.0;
    for (int k = 0; k < 100; ++k) {
      in.obstacles.clear();
      for (int i = 0; i < 20; ++i) in.obstacles.push_back(Point2(wall_x - x, -0.95 + 0.1 * i));
      const StepResult& r = controller.step(in);
      ASSERT_NE(r.outcome, StepOutcome::kFallback) << r.message;
      min_command = std::min(min_command, r.command.x());
      in.velocity = r.command;
      x += s.ocp.step_s * r.command.x();
    }
    const double clearance = wall_x - x - s.footprint.half_length;
    const std::string form = std::string(toString(effort)) + "/" + toString(jerk);
    EXPECT_GT(min_command, -1e-3) << form;
    EXPECT_GE(clearance, s.ocp.safety_margin - 1e-6) << form;
    EXPECT_LT(clearance, s.ocp.safety_margin + 0.07) << form;
  }
}

TEST(InputPenalty, NamesParseBack) {
  for (InputPenalty t : {InputPenalty::kAbsolute, InputPenalty::kReferenceDeviation}) {
    InputPenalty parsed = t == InputPenalty::kAbsolute ? InputPenalty::kReferenceDeviation
                                                   : InputPenalty::kAbsolute;
    ASSERT_TRUE(parseInputPenalty(toString(t), parsed));
    EXPECT_EQ(parsed, t);
  }
  InputPenalty unused;
  EXPECT_FALSE(parseInputPenalty("relative", unused));
  CbmpcSettings bad;
  bad.ocp.effort_term = static_cast<InputPenalty>(7);
  EXPECT_FALSE(bad.validate().empty());
  CbmpcSettings bad_jerk;
  bad_jerk.ocp.jerk_term = static_cast<InputPenalty>(-1);
  ASSERT_EQ(bad_jerk.validate().size(), 1u);
  EXPECT_EQ(bad_jerk.validate()[0].key, "ocp.jerk_term");
}

}  // namespace
