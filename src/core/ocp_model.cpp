#include "iwander_cbmpc/core/ocp_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/kinematics.h"

namespace iwander_cbmpc {
namespace {

// P = [[0, -1], [1, 0]]: the derivative of a rotation, Rot'(th) = P Rot(th).
double crossP(const Eigen::Vector2d& a, const Eigen::Vector2d& d) {
  return -a.x() * d.y() + a.y() * d.x();  // a^T P d
}

// Chains a partial derivative with respect to x_k through the Euler rollout onto u_0..u_{k-1}:
//   dq_k/dv_m = T Rot(th_m),  dq_k/domega_m = T P (q_k - q_{m+1}),  dth_k/domega_m = T.
void chainStateGradient(const Rollout& r, int k, double step_s, const Eigen::Vector3d& d_state,
                        InputSequence& grad) {
  const Eigen::Vector2d a = d_state.head<2>();
  const Eigen::Vector2d q_k = r.states[k].head<2>();
  for (int m = 0; m < k; ++m) {
    const double c = r.cos_theta[m];
    const double s = r.sin_theta[m];
    grad[m].x() += step_s * (c * a.x() + s * a.y());
    grad[m].y() += step_s * (-s * a.x() + c * a.y());
    grad[m].z() += step_s * (crossP(a, q_k - r.states[m + 1].head<2>()) + d_state.z());
  }
}

}  // namespace

void referenceInputs(const InputSequence& velocities, double step_s, InputSequence& inputs,
                     StateTrajectory& poses) {
  const std::size_t n = velocities.size();
  inputs.resize(n);
  poses.resize(n + 1);
  poses[0].setZero();
  for (std::size_t k = 0; k < n; ++k) {
    const Input& v = velocities[k];
    const double c = std::cos(poses[k].z());
    const double s = std::sin(poses[k].z());
    inputs[k] = Input(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
    poses[k + 1] = poses[k] + step_s * v;
  }
}

OcpModel::OcpModel(const OcpSettings& ocp, const FootprintSettings& footprint)
    : ocp_(ocp), cbf_(footprint), horizon_(ocp.horizon_steps), step_s_(ocp.step_s) {}

void OcpModel::computeRollout(const InputSequence& inputs, Rollout& r) const {
  r.states.resize(static_cast<std::size_t>(horizon_) + 1);
  r.cos_theta.resize(horizon_);
  r.sin_theta.resize(horizon_);
  r.states[0].setZero();
  for (int k = 0; k < horizon_; ++k) {
    const State& x = r.states[k];
    const double c = std::cos(x.z());
    const double s = std::sin(x.z());
    r.cos_theta[k] = c;
    r.sin_theta[k] = s;
    const Input& u = inputs[k];
    r.states[k + 1] =
        x + step_s_ * State(c * u.x() - s * u.y(), s * u.x() + c * u.y(), u.z());
  }
}

double OcpModel::cost(const OcpData& data, const InputSequence& u, const std::vector<double>& slack,
                      const Rollout& r, InputSequence* grad_u,
                      std::vector<double>* grad_s) const {
  const int n = horizon_;
  const double t = step_s_;
  const Eigen::Vector3d q = ocp_.weight_tracking;
  const Eigen::Vector3d rw = ocp_.weight_effort;
  const Eigen::Vector3d kw = ocp_.weight_jerk;
  const double inv_t2 = 1.0 / (t * t);
  double j = 0.0;

  if (grad_u) {
    grad_u->resize(n);
    for (auto& g : *grad_u) g.setZero();
  }

  // Tracking, with the adjoint through the rollout done by suffix sums (O(N)).
  Eigen::Vector2d suffix_a = Eigen::Vector2d::Zero();  // sum_{k>m} dJ/dq_k
  double suffix_c = 0.0;  // sum_{k>m} (dJ/dq_k)^T P q_k
  double suffix_b = 0.0;  // sum_{k>m} dJ/dtheta_k
  for (int k = n; k >= 1; --k) {
    const Eigen::Vector3d e = r.states[k] - data.reference[k];
    j += (q.array() * e.array().square()).sum();
    if (grad_u) {
      const Eigen::Vector3d de = 2.0 * q.cwiseProduct(e);
      suffix_a += de.head<2>();
      suffix_c += crossP(de.head<2>(), r.states[k].head<2>());
      suffix_b += de.z();
      // Contribution of steps k' >= k to input m = k - 1.
      const int m = k - 1;
      const double c = r.cos_theta[m];
      const double s = r.sin_theta[m];
      (*grad_u)[m].x() += t * (c * suffix_a.x() + s * suffix_a.y());
      (*grad_u)[m].y() += t * (-s * suffix_a.x() + c * suffix_a.y());
      (*grad_u)[m].z() +=
          t * (suffix_c - crossP(suffix_a, r.states[k].head<2>()) + suffix_b);
    }
  }

  const bool have_reference = static_cast<int>(data.reference_inputs.size()) == n;
  const bool effort_deviation =
      have_reference && data.effort_term == InputPenalty::kReferenceDeviation;
  const bool jerk_deviation = have_reference && data.jerk_term == InputPenalty::kReferenceDeviation;
  for (int k = 0; k < n; ++k) {
    const Input effort = effort_deviation ? Input(u[k] - data.reference_inputs[k]) : u[k];
    j += (rw.array() * effort.array().square()).sum();
    // d_k = u_k - f u_ref_k, d = 0 before k = 0 (ocp_model.h); the jerk of d is linear in u
    // with unit coefficients, so its gradient is the one of the plain jerk.
    const auto offset = [&](int m) -> Input {
      if (!jerk_deviation) return Input::Zero();
      if (m >= 0) return data.reference_inputs[m];
      return m == -1 ? data.previous_input : data.previous_input2;
    };
    const Input d0 = u[k] - offset(k);
    const Input d1 = (k >= 1 ? u[k - 1] : data.previous_input) - offset(k - 1);
    const Input d2 =
        (k >= 2 ? u[k - 2] : (k == 1 ? data.previous_input : data.previous_input2)) -
        offset(k - 2);
    const Eigen::Vector3d jerk = (d0 - 2.0 * d1 + d2) * inv_t2;
    j += (kw.array() * jerk.array().square()).sum();
    if (grad_u) {
      (*grad_u)[k] += 2.0 * rw.cwiseProduct(effort);
      const Eigen::Vector3d dj = 2.0 * kw.cwiseProduct(jerk) * inv_t2;
      (*grad_u)[k] += dj;
      if (k >= 1) (*grad_u)[k - 1] -= 2.0 * dj;
      if (k >= 2) (*grad_u)[k - 2] += dj;
    }
  }

  if (grad_s) grad_s->assign(n, 0.0);
  // A slack vector is empty (no slack) or has one entry per step; anything else is a bug.
  if (!slack.empty() && static_cast<int>(slack.size()) == n) {
    for (int k = 0; k < n; ++k) {
      const double s = slack[k];
      j += ocp_.slack_weight_linear * s + ocp_.slack_weight_quadratic * s * s;
      if (grad_s) (*grad_s)[k] = ocp_.slack_weight_linear + 2.0 * ocp_.slack_weight_quadratic * s;
    }
  }
  return j;
}

double OcpModel::row(const Rollout& r, const InputSequence& u, int k, const Point2& p, int face,
                     double h_floor) const {
  return cbf_.row(r.states[k], u[k], p, face, ocp_.cbf_rate, h_floor);
}

int OcpModel::rowFace(const OcpData& data, const Rollout& r, const InputSequence& u, int k,
                      std::size_t i) const {
  return cbf_.rowFace(r.states[k], u[k], data.obstacles[i], ocp_.cbf_rate, data.floorOf(i),
                      data.row_face, ocp_.corner_face_margin,
                      eitherFaceHolds(cbf_, data.obstacles[i], ocp_, data.kindOf(i)));
}

void OcpModel::rowGradient(const Rollout& r, const InputSequence& u, int k, const Point2& p,
                           int face, double h_floor, InputSequence& grad) const {
  (void)h_floor;  // the floor shifts the row, not its slope
  Eigen::Vector3d d_state;
  Eigen::Vector3d d_input;
  cbf_.rowGradient(r.states[k], u[k], p, face, ocp_.cbf_rate, d_state, d_input);
  for (int m = 0; m <= k; ++m) grad[m].setZero();
  grad[k] = d_input;
  chainStateGradient(r, k, step_s_, d_state, grad);
}

double OcpModel::maxViolation(const OcpData& data, const InputSequence& u,
                              const std::vector<double>& slack, const Rollout& r) const {
  // std::max drops NaN, so non-finite numbers are caught before any comparison.
  const double inf = std::numeric_limits<double>::infinity();
  if (static_cast<int>(u.size()) != horizon_) return inf;
  for (const Input& uk : u) {
    if (!uk.allFinite()) return inf;
  }
  if (!slack.empty() && static_cast<int>(slack.size()) != horizon_) return inf;
  for (double s : slack) {
    if (!std::isfinite(s)) return inf;
  }
  double worst = 0.0;
  Input lower;
  Input upper;
  for (int k = 0; k < horizon_; ++k) {
    inputBounds(data, k, lower, upper);
    for (int d = 0; d < 3; ++d) {
      worst = std::max({worst, u[k][d] - upper[d], lower[d] - u[k][d]});
    }
    const double s = slack.empty() ? 0.0 : slack[k];
    worst = std::max(worst, -s);
    for (std::size_t i = 0; i < data.obstacles.size(); ++i) {
      const Point2& p = data.obstacles[i];
      const int face = rowFace(data, r, u, k, i);
      worst = std::max(worst, -(row(r, u, k, p, face, data.floorOf(i)) + s));
    }
  }
  // NaN anywhere must never read as "feasible".
  return std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
}

void OcpModel::inputBounds(const OcpData& data, int k, Input& lower, Input& upper) const {
  upper = ocp_.input_limit;
  lower = -ocp_.input_limit;
  if (data.yaw_band >= 0.0 && static_cast<std::size_t>(k) < data.yaw_rate_reference.size()) {
    // The walker may turn with the user, slower than the user asks, or not at all; beyond the
    // band never against the user's turn or faster than it.
    const double reference = data.yaw_rate_reference[static_cast<std::size_t>(k)];
    upper.z() = std::min(upper.z(), std::max(0.0, reference) + data.yaw_band);
    lower.z() = std::max(lower.z(), std::min(0.0, reference) - data.yaw_band);
  }
}

}  // namespace iwander_cbmpc
