#include "iwander_cbmpc/core/solver/input_preconditioner.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {

InputPreconditioner::InputPreconditioner(const OcpSettings& ocp, int horizon, double step_s)
    : n_(horizon) {
  const double t = step_s;
  Eigen::MatrixXd second_diff = Eigen::MatrixXd::Zero(n_, n_);  // jerk rows without history
  for (int k = 0; k < n_; ++k) {
    second_diff(k, k) = 1.0;
    if (k >= 1) second_diff(k, k - 1) = -2.0;
    if (k >= 2) second_diff(k, k - 2) = 1.0;
  }
  // x_k = T sum_{m<k} u_m at theta = 0 (k = 1..N): lower-triangular ones.
  const Eigen::MatrixXd sum = Eigen::MatrixXd::Ones(n_, n_).triangularView<Eigen::Lower>();
  for (int d = 0; d < 3; ++d) {
    const Eigen::MatrixXd hessian =
        2.0 * (ocp.weight_effort[d] * Eigen::MatrixXd::Identity(n_, n_) +
               ocp.weight_jerk[d] / std::pow(t, 4) * second_diff.transpose() * second_diff +
               ocp.weight_tracking[d] * t * t * sum.transpose() * sum);
    const Eigen::LLT<Eigen::MatrixXd> llt(hessian);
    const Eigen::MatrixXd l = llt.matrixL();
    lt_[d] = l.transpose();
    g_[d] = l.transpose().triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(n_, n_));
  }
  slack_scale_ = std::sqrt(std::max(2.0 * ocp.slack_weight_quadratic, 1.0));
}

void InputPreconditioner::encode(const InputSequence& u, const std::vector<double>& slack,
                                 double* x) const {
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < n_; ++k) {
      double y = 0.0;
      for (int m = k; m < n_; ++m) y += lt_[d](k, m) * u[m][d];
      x[d * n_ + k] = y;
    }
  }
  for (int k = 0; k < n_; ++k) x[3 * n_ + k] = slack[k] * slack_scale_;
}

void InputPreconditioner::decodeInputs(const double* x, InputSequence& u) const {
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < n_; ++k) {
      double value = 0.0;
      for (int m = k; m < n_; ++m) value += g_[d](k, m) * x[d * n_ + m];
      u[k][d] = value;
    }
  }
}

void InputPreconditioner::toVariableGradient(const InputSequence& grad_u, int k_max, double sign,
                                             double* out) const {
  for (int d = 0; d < 3; ++d) {
    for (int j = 0; j < n_; ++j) {
      double acc = 0.0;
      const int m_max = std::min(j, k_max);
      for (int m = 0; m <= m_max; ++m) acc += g_[d](m, j) * grad_u[m][d];
      out[d * n_ + j] = sign * acc;
    }
  }
}

}  // namespace iwander_cbmpc
