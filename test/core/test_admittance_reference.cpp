// The admittance reference M xdd + D xd = F (paper Eq. (1)) integrated with RK4, against the
// closed form per axis with x(0) = 0, v(0) = v0, lambda = D / M:
//   v(t) = F/D + (v0 - F/D) e^{-lambda t}
//   x(t) = F t / D + (v0 - F/D) (M/D) (1 - e^{-lambda t})
//
// How close RK4 must be: on v' = -lambda (v - F/D) one RK4 step multiplies the transient by the
// Taylor polynomial R(z) = 1 - z + z^2/2 - z^3/6 + z^4/24 (z = lambda T) instead of e^{-z};
// |R - e^{-z}| <= z^5 / 120, so after k steps the error is about k e^{-(k-1) z} z^5/120 times
// |v0 - F/D|. For Table II (z = 0.1) the worst k gives 3.3e-7 per m/s of transient; with
// transients of at most 0.25 m/s below that is 8.3e-8, inside the 1e-7 asked for. The
// position error is (M/D) times the velocity error: x + (M/D) v - F t / D is a linear
// invariant of the ODE, and every Runge-Kutta method preserves linear invariants exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "iwander_cbmpc/core/admittance_reference.h"

using iwander_cbmpc::AdmittanceSettings;
using iwander_cbmpc::Input;
using iwander_cbmpc::State;
using iwander_cbmpc::StateTrajectory;
using iwander_cbmpc::Wrench;

constexpr double kClosedFormTol = 1e-7;
constexpr double kExactTol = 1e-12;

struct AdmittanceCase {
  const char* name;
  Eigen::Vector3d mass;
  Eigen::Vector3d damping;
  Wrench wrench;
  Input v0;
  double step_s;
  int steps;
};

// Table II: M = D = 20, T = 0.1, N = 20 (lambda T = 0.1). Transients |v0 - F/D| =
// (0.1, 0.25, 0.2) m/s. The stiff case has lambda = 10 per axis; to stay near 1e-7 it needs a
// 20 times shorter step (lambda T = 0.05, worst error ~2e-8 per m/s).
static const AdmittanceCase kTableTwo{"table_ii",
                                      Eigen::Vector3d(20.0, 20.0, 20.0),
                                      Eigen::Vector3d(20.0, 20.0, 20.0),
                                      Wrench(8.0, -5.0, 2.0),
                                      Input(0.3, 0.0, -0.1),
                                      0.1,
                                      20};
static const AdmittanceCase kStiff{"stiff",
                                   Eigen::Vector3d(2.0, 4.0, 1.0),
                                   Eigen::Vector3d(20.0, 40.0, 10.0),
                                   Wrench(5.0, -8.0, 1.0),
                                   Input(0.2, 0.3, -0.4),
                                   0.005,
                                   40};

static AdmittanceSettings settingsOf(const AdmittanceCase& c) {
  AdmittanceSettings a;
  a.mass = c.mass;
  a.damping = c.damping;
  return a;
}

static Input closedFormVelocity(const AdmittanceCase& c, double t) {
  Input v;
  for (int d = 0; d < 3; ++d) {
    const double terminal = c.wrench[d] / c.damping[d];
    v[d] = terminal + (c.v0[d] - terminal) * std::exp(-c.damping[d] / c.mass[d] * t);
  }
  return v;
}

static State closedFormPosition(const AdmittanceCase& c, double t) {
  State x;
  for (int d = 0; d < 3; ++d) {
    const double terminal = c.wrench[d] / c.damping[d];
    const double tau = c.mass[d] / c.damping[d];
    x[d] = terminal * t + (c.v0[d] - terminal) * tau * (1.0 - std::exp(-t / tau));
  }
  return x;
}

// The exact one-step map of classical RK4 on the linear system y' = A y + b, y = (x, v),
// A = [[0, 1], [0, -D/M]], b = (0, F/M): y+ = Phi y + Psi b with
// Phi = sum_{i=0..4} (hA)^i / i!, Psi = h sum_{i=0..3} (hA)^i / (i+1)!.
// This pins the integrator to RK4 itself (a lower-order or mis-weighted scheme would differ
// at 1e-5 or worse), independently of the code under test.
static void exactRk4(const AdmittanceCase& c, int steps, State& x, Input& v) {
  for (int d = 0; d < 3; ++d) {
    Eigen::Matrix2d ha;
    ha << 0.0, c.step_s, 0.0, -c.step_s * c.damping[d] / c.mass[d];
    const Eigen::Matrix2d i2 = Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d ha2 = ha * ha;
    const Eigen::Matrix2d ha3 = ha2 * ha;
    const Eigen::Matrix2d ha4 = ha3 * ha;
    const Eigen::Matrix2d phi = i2 + ha + ha2 / 2.0 + ha3 / 6.0 + ha4 / 24.0;
    const Eigen::Matrix2d psi = c.step_s * (i2 + ha / 2.0 + ha2 / 6.0 + ha3 / 24.0);
    const Eigen::Vector2d b(0.0, c.wrench[d] / c.mass[d]);
    Eigen::Vector2d y(0.0, c.v0[d]);
    for (int k = 0; k < steps; ++k) y = phi * y + psi * b;
    x[d] = y[0];
    v[d] = y[1];
  }
}

static void expectMatchesClosedForm(const AdmittanceCase& c) {
  SCOPED_TRACE(c.name);
  StateTrajectory reference;
  iwander_cbmpc::admittanceReference(settingsOf(c), c.wrench, c.v0, c.step_s, c.steps,
                                     reference);
  ASSERT_EQ(reference.size(), static_cast<std::size_t>(c.steps) + 1);
  for (int k = 0; k <= c.steps; ++k) {
    const double t = k * c.step_s;
    EXPECT_VEC_NEAR(reference[static_cast<std::size_t>(k)], closedFormPosition(c, t),
                    kClosedFormTol)
        << "k = " << k;
    EXPECT_VEC_NEAR(iwander_cbmpc::admittanceVelocity(settingsOf(c), c.wrench, c.v0, c.step_s, k),
                    closedFormVelocity(c, t), kClosedFormTol)
        << "k = " << k;
  }
}

TEST(AdmittanceReference, MatchesTheClosedFormForTableTwo) { expectMatchesClosedForm(kTableTwo); }

TEST(AdmittanceReference, MatchesTheClosedFormForAStiffAdmittance) {
  expectMatchesClosedForm(kStiff);
}

TEST(AdmittanceReference, IsExactlyClassicalRk4) {
  for (const AdmittanceCase& c : {kTableTwo, kStiff}) {
    SCOPED_TRACE(c.name);
    StateTrajectory reference;
    iwander_cbmpc::admittanceReference(settingsOf(c), c.wrench, c.v0, c.step_s, c.steps,
                                       reference);
    for (int k = 0; k <= c.steps; k += 5) {
      State x;
      Input v;
      exactRk4(c, k, x, v);
      EXPECT_VEC_NEAR(reference[static_cast<std::size_t>(k)], x, kExactTol) << "k = " << k;
      EXPECT_VEC_NEAR(
          iwander_cbmpc::admittanceVelocity(settingsOf(c), c.wrench, c.v0, c.step_s, k), v,
          kExactTol)
          << "k = " << k;
    }
  }
}

TEST(AdmittanceReference, PreservesTheLinearInvariantOfTheOde) {
  // x + (M/D) v - F t / D = (M/D) v0 for the exact solution and for any Runge-Kutta step, so
  // the pose and velocity outputs must agree with each other to rounding.
  const AdmittanceCase& c = kTableTwo;
  StateTrajectory reference;
  iwander_cbmpc::admittanceReference(settingsOf(c), c.wrench, c.v0, c.step_s, c.steps, reference);
  for (int k = 0; k <= c.steps; ++k) {
    const Input v = iwander_cbmpc::admittanceVelocity(settingsOf(c), c.wrench, c.v0, c.step_s, k);
    const double t = k * c.step_s;
    for (int d = 0; d < 3; ++d) {
      const double tau = c.mass[d] / c.damping[d];
      EXPECT_NEAR(reference[static_cast<std::size_t>(k)][d] + tau * v[d] -
                      c.wrench[d] * t / c.damping[d],
                  tau * c.v0[d], kExactTol)
          << "k = " << k << " axis " << d;
    }
  }
}

TEST(AdmittanceReference, StartsAtZeroAndHasNPlusOnePoses) {
  StateTrajectory reference(3, State::Constant(9.0));  // stale content must be replaced
  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, Wrench(10.0, 5.0, 1.0),
                                     Input(0.5, -0.2, 0.1), 0.1, 20, reference);
  ASSERT_EQ(reference.size(), 21u);
  EXPECT_VEC_NEAR(reference[0], State::Zero(), 0.0);
  // A pose that stays zero past k = 0 would mean the horizon was never integrated.
  EXPECT_GT(reference[20].x(), 0.0);

  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, Wrench(10.0, 5.0, 1.0),
                                     Input::Zero(), 0.1, 0, reference);
  ASSERT_EQ(reference.size(), 1u);
  EXPECT_VEC_NEAR(reference[0], State::Zero(), 0.0);
}

TEST(AdmittanceReference, DefaultsAreTableTwo) {
  // With the default settings the reference equals the explicit Table II case.
  const AdmittanceCase& c = kTableTwo;
  StateTrajectory from_defaults;
  StateTrajectory explicit_settings;
  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, c.wrench, c.v0, c.step_s, c.steps,
                                     from_defaults);
  iwander_cbmpc::admittanceReference(settingsOf(c), c.wrench, c.v0, c.step_s, c.steps,
                                     explicit_settings);
  ASSERT_EQ(from_defaults.size(), explicit_settings.size());
  for (std::size_t k = 0; k < from_defaults.size(); ++k) {
    EXPECT_VEC_NEAR(from_defaults[k], explicit_settings[k], 0.0) << "k = " << k;
  }
}

TEST(AdmittanceReference, ZeroWrenchFromRestStaysAtRest) {
  StateTrajectory reference;
  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, Wrench::Zero(), Input::Zero(), 0.1, 20,
                                     reference);
  ASSERT_EQ(reference.size(), 21u);
  for (std::size_t k = 0; k < reference.size(); ++k) {
    EXPECT_VEC_NEAR(reference[k], State::Zero(), 0.0) << "k = " << k;
  }
  EXPECT_VEC_NEAR(iwander_cbmpc::admittanceVelocity(AdmittanceSettings{}, Wrench::Zero(),
                                                    Input::Zero(), 0.1, 20),
                  Input::Zero(), 0.0);
}

TEST(AdmittanceReference, ZeroWrenchWhileMovingCoastsDown) {
  // F = 0, v0 = 1 m/s, M = D: v(t) = e^{-t}, x(t) = 1 - e^{-t}; the walker rolls out 0.865 m
  // over the 2 s horizon rather than stopping dead.
  const Input v0(1.0, 0.0, 0.0);
  const Input v = iwander_cbmpc::admittanceVelocity(AdmittanceSettings{}, Wrench::Zero(), v0, 0.1,
                                                    20);
  // Transient of 1 m/s at k = 20: error ~ 20 e^{-1.9} z^5/120 = 2.5e-7.
  EXPECT_NEAR(v.x(), std::exp(-2.0), 3e-7);
  EXPECT_EQ(v.y(), 0.0);
  EXPECT_EQ(v.z(), 0.0);
  StateTrajectory reference;
  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, Wrench::Zero(), v0, 0.1, 20, reference);
  EXPECT_NEAR(reference.back().x(), 1.0 - std::exp(-2.0), 3e-7);
}

TEST(AdmittanceReference, SteadyStateVelocityIsKept) {
  // v0 = F/D is the equilibrium: the reference moves at constant speed F/D.
  const Wrench f(10.0, -4.0, 3.0);
  const Input v0 = f / 20.0;
  const Input v = iwander_cbmpc::admittanceVelocity(AdmittanceSettings{}, f, v0, 0.1, 20);
  EXPECT_VEC_NEAR(v, v0, kExactTol);
  StateTrajectory reference;
  iwander_cbmpc::admittanceReference(AdmittanceSettings{}, f, v0, 0.1, 20, reference);
  for (std::size_t k = 0; k < reference.size(); ++k) {
    EXPECT_VEC_NEAR(reference[k], v0 * (0.1 * static_cast<double>(k)), kExactTol)
        << "k = " << k;
  }
}

TEST(AdmittanceVelocity, ZeroStepsReturnsTheInitialVelocity) {
  const Input v0(0.3, -0.7, 0.2);
  EXPECT_VEC_NEAR(
      iwander_cbmpc::admittanceVelocity(AdmittanceSettings{}, Wrench(5.0, 5.0, 5.0), v0, 0.1, 0),
      v0, 0.0);
}
