// Step 1 of the working-set SLSQP solver (slsqp_ocp_solver.cpp): the change of variables in
// which SLSQP works.
//
// Per input channel d (vx, vy, omega) the plan's inputs are u_d = G_d y_d with G_d = L_d^{-T},
// where L_d L_d^T = H_d is the constant part of the OCP cost's Hessian in that channel: effort
// 2 R_d I, jerk 2 K_d / T^4 D2^T D2 (D2 the second difference without history), and
// Gauss-Newton tracking 2 Q_d T^2 S^T S at theta = 0 (S the lower-triangular ones: x_k = T sum
// u_m). In y the cost Hessian is then close to the identity, so SLSQP's BFGS, which starts from
// the identity, is nearly exact from its first iteration. The slack s_k, when present, is
// scaled by sqrt(2 rho_2) for the same reason. y_d = L_d^T u_d; both factors are triangular, so
// u_k depends on y_j for j >= k only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

class InputPreconditioner {
 public:
  /// From the OCP's weights: horizon N steps of step_s [s].
  InputPreconditioner(const OcpSettings& ocp, int horizon, double step_s);

  int horizon() const { return n_; }
  /// sigma_k = s_k * slackScale() is the slack variable SLSQP sees.
  double slackScale() const { return slack_scale_; }

  /// x = (y_vx, y_vy, y_omega, sigma): 3 N entries, or 4 N with the slack. `x` holds 4 N.
  void encode(const InputSequence& u, const std::vector<double>& slack, double* x) const;
  /// The inputs of x (its first 3 N entries) into `u` (N entries).
  void decodeInputs(const double* x, InputSequence& u) const;

  /// grad_y_d = G_d^T grad_u_d, times `sign`, into out[d N + j], for a gradient whose entries
  /// m > k_max are zero (a row at step k_max depends on u_0 .. u_k_max only).
  void toVariableGradient(const InputSequence& grad_u, int k_max, double sign, double* out) const;

  /// du_k[d] / dy_j[d] (zero for j < k).
  double inputSensitivity(int channel, int k, int j) const { return g_[channel](k, j); }

 private:
  int n_;
  std::array<Eigen::MatrixXd, 3> lt_;  ///< L_d^T (upper triangular): y = L^T u
  std::array<Eigen::MatrixXd, 3> g_;   ///< G_d = L_d^{-T} (upper triangular): u = G y
  double slack_scale_ = 1.0;
};

}  // namespace iwander_cbmpc
