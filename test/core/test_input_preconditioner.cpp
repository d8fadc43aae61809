// The solver's change of variables (core/solver/input_preconditioner.h): u = G y round-trips,
// the gradient map is G^T, and in y the OCP cost's Hessian is the identity where the cost is
// quadratic (theta stays 0: one channel at a time, no obstacle, zero reference and history),
// checked by central finite differences of OcpModel::cost, not by re-deriving the Hessian.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "iwander_cbmpc/core/ocp_model.h"
#include "iwander_cbmpc/core/solver/input_preconditioner.h"

using namespace iwander_cbmpc;

namespace {

constexpr int kN = 8;

InputSequence randomInputs(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  InputSequence v(kN);
  for (auto& x : v) x = Input(u(rng), u(rng), u(rng));
  return v;
}

OcpSettings settingsWithHorizon() {
  OcpSettings ocp;
  ocp.horizon_steps = kN;
  return ocp;
}

}  // namespace

TEST(InputPreconditioner, EncodeThenDecodeReturnsTheInputs) {
  const OcpSettings ocp = settingsWithHorizon();
  const InputPreconditioner p(ocp, kN, ocp.step_s);
  std::mt19937 rng(3);
  const InputSequence u = randomInputs(rng);
  const std::vector<double> slack(kN, 0.25);
  std::vector<double> x(4 * kN);
  p.encode(u, slack, x.data());
  InputSequence back(kN, Input::Constant(7.0));
  p.decodeInputs(x.data(), back);
  for (int k = 0; k < kN; ++k) EXPECT_LT((back[k] - u[k]).norm(), 1e-12) << k;
  for (int k = 0; k < kN; ++k) EXPECT_DOUBLE_EQ(x[3 * kN + k], 0.25 * p.slackScale());
}

TEST(InputPreconditioner, InputAtStepKDependsOnLaterVariablesOnly) {
  const OcpSettings ocp = settingsWithHorizon();
  const InputPreconditioner p(ocp, kN, ocp.step_s);
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < kN; ++k) {
      for (int j = 0; j < k; ++j) EXPECT_EQ(p.inputSensitivity(d, k, j), 0.0);
      EXPECT_GT(p.inputSensitivity(d, k, k), 0.0);
    }
  }
}

TEST(InputPreconditioner, GradientMapIsTheTransposeOfTheInputMap) {
  // <grad_u, du> = <grad_y, dy> for du = G dy: the chain rule the SLSQP callbacks rely on.
  const OcpSettings ocp = settingsWithHorizon();
  const InputPreconditioner p(ocp, kN, ocp.step_s);
  std::mt19937 rng(5);
  const InputSequence grad_u = randomInputs(rng);
  std::vector<double> grad_y(3 * kN);
  p.toVariableGradient(grad_u, kN - 1, 1.0, grad_y.data());
  std::vector<double> dy(4 * kN, 0.0);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  for (int i = 0; i < 3 * kN; ++i) dy[i] = r(rng);
  InputSequence du(kN);
  p.decodeInputs(dy.data(), du);
  double lhs = 0.0;
  double rhs = 0.0;
  for (int k = 0; k < kN; ++k) lhs += grad_u[k].dot(du[k]);
  for (int i = 0; i < 3 * kN; ++i) rhs += grad_y[i] * dy[i];
  EXPECT_NEAR(lhs, rhs, 1e-10);
  // A gradient that ends at k_max: the entries beyond it are ignored (they are zero).
  InputSequence truncated = grad_u;
  for (int k = 4; k < kN; ++k) truncated[k] = Input::Constant(99.0);
  std::vector<double> a(3 * kN), b(3 * kN);
  InputSequence zeroed = grad_u;
  for (int k = 4; k < kN; ++k) zeroed[k].setZero();
  p.toVariableGradient(truncated, 3, -1.0, a.data());
  p.toVariableGradient(zeroed, kN - 1, -1.0, b.data());
  for (int i = 0; i < 3 * kN; ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << i;
}

TEST(InputPreconditioner, CostHessianInTheVariablesIsTheIdentity) {
  const OcpSettings ocp = settingsWithHorizon();
  const FootprintSettings footprint;
  const OcpModel model(ocp, footprint);
  const InputPreconditioner p(ocp, kN, ocp.step_s);
  OcpData data;
  data.reference.assign(kN + 1, State::Zero());
  const std::vector<double> slack(kN, 0.0);
  const auto costAt = [&](const std::vector<double>& y) {
    InputSequence u(kN);
    p.decodeInputs(y.data(), u);
    Rollout r;
    model.computeRollout(u, r);
    return model.cost(data, u, slack, r, nullptr, nullptr);
  };
  const double h = 1e-3;  // the cost is quadratic here: central differences are exact to rounding
  for (int d = 0; d < 3; ++d) {
    for (int a = 0; a < kN; ++a) {
      for (int b = 0; b < kN; ++b) {
        std::vector<double> y(4 * kN, 0.0);
        const auto at = [&](double sa, double sb) {
          std::vector<double> z = y;
          z[d * kN + a] += sa;
          z[d * kN + b] += sb;
          return costAt(z);
        };
        const double second = (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4.0 * h * h);
        EXPECT_NEAR(second, a == b ? 1.0 : 0.0, 1e-6) << "channel " << d << " (" << a << ", " << b << ")";
      }
    }
  }
}
