// The effort term's steady state, derived and checked. Along one axis in free space (x at
// heading 0, or yaw alone) the OCP is the linear least-squares problem
//   min_u  sum_{k=1..N} Q (T sum_{m<k} u_m - r_k)^2 + R sum_k (u_k - e u_ref_k)^2
//          + K / T^4 sum_k (u_k - 2 u_{k-1} + u_{k-2})^2,    u_{-1} = u_{-2} = v,
// with r the admittance reference from the measured velocity v under the wrench F, u_ref its
// own inputs (ocp_model.h), e = 0 (absolute) or 1 (reference_deviation). Its minimiser's first
// input is linear in (v, F): u_0 = a v + b F. The closed loop settles where u_0 = v, so
//   v_ss = b F / (1 - a),   effective damping D_eff = F / v_ss = (1 - a) / b.
// With e = 1 the fixed point is u = u_ref = F / D (no tracking error, no effort deviation, no
// jerk at constant velocity), so D_eff = D exactly. The test computes a and b from the formula
// (Eigen, nothing of the solver) and checks both forms against the controller in closed loop.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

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
  admittanceReference(s.admittance, w, v0, t, n, ref);
  InputSequence u_ref;
  referenceInputs(ref, t, u_ref);
  const double e = s.ocp.effort_term == EffortTerm::kReferenceDeviation ? 1.0 : 0.0;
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
  const Eigen::VectorXd g = q * t * lower.transpose() * rk + r * e * uref -
                            kj * d2.transpose() * c * v;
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

CbmpcSettings settingsWith(EffortTerm term) {
  CbmpcSettings s;
  s.ocp.effort_term = term;
  s.solver.max_solve_time_s = 2.0;
  return s;
}

TEST(EffortTerm, ReferenceDeviationIsExactlyTheAdmittanceDamping) {
  const CbmpcSettings s = settingsWith(EffortTerm::kReferenceDeviation);
  for (int axis : {0, 2}) {
    EXPECT_NEAR(derivedDamping(s, axis), s.admittance.damping[axis],
                1e-9 * s.admittance.damping[axis])
        << "axis " << axis;
  }
}

TEST(EffortTerm, AbsoluteMakesTheWalkerHeavierThanItsModel) {
  // Table II's weights: the derived steady state is about 0.4 of F / D (the walker 2.5 times as
  // heavy in translation, about 2 times in yaw).
  const CbmpcSettings s = settingsWith(EffortTerm::kAbsolute);
  const double dx = derivedDamping(s, 0);
  const double dyaw = derivedDamping(s, 2);
  EXPECT_GT(dx / s.admittance.damping.x(), 2.0);
  EXPECT_LT(dx / s.admittance.damping.x(), 3.0);
  EXPECT_GT(dyaw / s.admittance.damping.z(), 1.5);
  EXPECT_LT(dyaw / s.admittance.damping.z(), 2.5);
}

TEST(EffortTerm, ClosedLoopSettlesWhereTheDerivationSays) {
  // 10 N (0.5 m/s for the model) and 2 N m (0.1 rad/s): inside the input limits, so the
  // unconstrained derivation applies.
  for (EffortTerm term : {EffortTerm::kReferenceDeviation, EffortTerm::kAbsolute}) {
    const CbmpcSettings s = settingsWith(term);
    const double fx = 10.0;
    const double tz = 2.0;
    EXPECT_NEAR(closedLoopSpeed(s, 0, fx), fx / derivedDamping(s, 0), 2e-3 * fx / s.admittance.damping.x())
        << toString(term);
    EXPECT_NEAR(closedLoopSpeed(s, 2, tz), tz / derivedDamping(s, 2), 2e-3 * tz / s.admittance.damping.z())
        << toString(term);
  }
}

TEST(EffortTerm, NamesParseBack) {
  for (EffortTerm t : {EffortTerm::kAbsolute, EffortTerm::kReferenceDeviation}) {
    EffortTerm parsed = t == EffortTerm::kAbsolute ? EffortTerm::kReferenceDeviation
                                                   : EffortTerm::kAbsolute;
    ASSERT_TRUE(parseEffortTerm(toString(t), parsed));
    EXPECT_EQ(parsed, t);
  }
  EffortTerm unused;
  EXPECT_FALSE(parseEffortTerm("relative", unused));
  CbmpcSettings bad;
  bad.ocp.effort_term = static_cast<EffortTerm>(7);
  EXPECT_FALSE(bad.validate().empty());
}

}  // namespace
