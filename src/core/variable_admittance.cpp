#include "iwander_cbmpc/core/variable_admittance.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"

namespace iwander_cbmpc {
namespace {

// Below this planar speed the walker is taken as at rest: the direction of motion is undefined,
// so no obstacle can be "ahead" and no extra damping is added (header contract).
constexpr double kRestSpeed = 1e-6;

// A point this close to the base centre has no usable direction dp_hat; it lies deep inside
// the footprint, where the CB-MPC's escape rule, not the AC's damping, is what matters.
constexpr double kMinPointRange = 1e-12;

bool allFinite(const PointList& points) {
  return std::all_of(points.begin(), points.end(),
                     [](const Point2& p) { return p.allFinite(); });
}

// w_d(d): 1 inside d_min, linear down to 0 at d_0, 0 beyond.
double distanceWeight(const VariableAdmittanceSettings& s, double d) {
  if (d <= s.saturation_distance) return 1.0;
  if (d >= s.activation_distance) return 0.0;
  return (s.activation_distance - d) / (s.activation_distance - s.saturation_distance);
}

// The AC has no validate() for the footprint and the limit, so they get the same
// "key message" form as describe() produces.
std::string describeGeometry(const FootprintSettings& footprint, const Eigen::Vector3d& limit) {
  std::vector<SettingsViolation> out;
  auto positive = [&out](const std::string& key, double v) {
    if (std::isfinite(v) && v > 0.0) return;  // written as "holds" so NaN fails
    std::ostringstream os;
    os << "is " << v << ", must be finite and > 0";
    out.push_back({key, os.str()});
  };
  positive("footprint.half_length", footprint.half_length);
  positive("footprint.half_width", footprint.half_width);
  for (int d = 0; d < 3; ++d) positive("input_limit[" + std::to_string(d) + "]", limit[d]);
  return describe(out);
}

// phi(l) = (1 - exp(-l T)) / l, the zero-order-hold gain of x' = -l x + u over T; T at l = 0.
// expm1 keeps it exact for small l T, where 1 - exp(-l T) would cancel.
double zeroOrderHoldGain(double rate, double step_s) {
  const double x = rate * step_s;
  if (std::fabs(x) < 1e-12) return step_s;
  return -std::expm1(-x) / rate;
}

}  // namespace

VariableAdmittance::VariableAdmittance(const VariableAdmittanceSettings& settings,
                                       const FootprintSettings& footprint,
                                       const Eigen::Vector3d& input_limit)
    : settings_(settings), footprint_(footprint), input_limit_(input_limit) {
  const auto violations = validate(settings);
  if (!violations.empty()) throw std::invalid_argument(describe(violations));
  const std::string geometry = describeGeometry(footprint, input_limit);
  if (!geometry.empty()) throw std::invalid_argument(geometry);
}

Eigen::Matrix2d VariableAdmittance::extraDamping(const Input& velocity,
                                                 const PointList& obstacles) const {
  Eigen::Matrix2d extra = Eigen::Matrix2d::Zero();
  const Eigen::Vector2d planar = velocity.head<2>();
  if (!planar.allFinite()) return extra;
  const double speed = planar.norm();
  if (speed < kRestSpeed) return extra;
  const Eigen::Vector2d u_hat = planar / speed;

  const FootprintCbf cbf(footprint_);
  const std::size_t n = obstacles.size();
  // Single-linkage grouping by union-find: root_[i] is a point of i's obstacle. The AC is the
  // baseline, not the safety path: a small vector per step is acceptable here.
  std::vector<std::size_t> root(n);
  for (std::size_t i = 0; i < n; ++i) root[i] = i;
  const auto find = [&root](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  const double gap = settings_.obstacle_cluster_gap;
  for (std::size_t i = 0; i < n && gap > 0.0; ++i) {
    if (!obstacles[i].allFinite()) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (obstacles[j].allFinite() && (obstacles[i] - obstacles[j]).norm() <= gap) {
        root[find(i)] = find(j);
      }
    }
  }
  // Per obstacle, its point nearest the footprint: nearest[r] for each root r.
  std::vector<std::size_t> nearest(n, n);
  std::vector<double> nearest_clearance(n, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& p = obstacles[i];
    if (!p.allFinite() || p.norm() < kMinPointRange) continue;
    const std::size_t r = find(i);
    const double d = cbf.clearance(p);
    if (d < nearest_clearance[r]) {
      nearest_clearance[r] = d;
      nearest[r] = i;
    }
  }
  for (std::size_t r = 0; r < n; ++r) {
    if (nearest[r] == n) continue;
    const Point2& p = obstacles[nearest[r]];
    const Eigen::Vector2d p_hat = p / p.norm();
    const double g_dir = std::max(0.0, u_hat.dot(p_hat));
    const double alpha =
        settings_.max_extra_damping * distanceWeight(settings_, nearest_clearance[r]) * g_dir;
    extra += alpha * p_hat * p_hat.transpose();
  }
  return extra;
}

Input VariableAdmittance::step(const Input& velocity, const Wrench& wrench,
                               const PointList& obstacles, double step_s) const {
  // A zero command makes the caller brake; a non-positive period has no meaningful update.
  if (!velocity.allFinite() || !wrench.allFinite() || !allFinite(obstacles) ||
      !std::isfinite(step_s) || step_s <= 0.0) {
    return Input::Zero();
  }
  const Eigen::Vector3d& mass = settings_.admittance.mass;
  const Eigen::Vector3d& damping = settings_.admittance.damping;

  // Planar block, exactly over the period with D and F held: in w = M^(1/2) v the model is
  // w' = M^(-1/2) F - S w with S = M^(-1/2) D M^(-1/2) symmetric positive definite (dD is a sum
  // of PSD projections), so with S = V diag(l) V^T
  //   w(T) = V diag(exp(-l T)) V^T w + V diag(phi(l)) V^T M^(-1/2) F,  phi(l) = (1 - exp(-l T)) / l.
  const Eigen::Vector2d root_mass = mass.head<2>().cwiseSqrt();
  const Eigen::Matrix2d planar_damping =
      Eigen::Matrix2d(damping.head<2>().asDiagonal()) + extraDamping(velocity, obstacles);
  const Eigen::Matrix2d scaled =
      root_mass.cwiseInverse().asDiagonal() * planar_damping * root_mass.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scaled);
  if (eigen.info() != Eigen::Success) return Input::Zero();
  const Eigen::Matrix2d& basis = eigen.eigenvectors();
  Eigen::Vector2d decay;
  Eigen::Vector2d gain;
  for (int i = 0; i < 2; ++i) {
    const double rate = eigen.eigenvalues()[i];
    decay[i] = std::exp(-rate * step_s);
    gain[i] = zeroOrderHoldGain(rate, step_s);
  }
  const Eigen::Vector2d w = root_mass.cwiseProduct(velocity.head<2>());
  const Eigen::Vector2d drive = root_mass.cwiseInverse().cwiseProduct(wrench.head<2>());
  const Eigen::Vector2d w_next = basis * (decay.asDiagonal() * (basis.transpose() * w)) +
                                 basis * (gain.asDiagonal() * (basis.transpose() * drive));

  Input next;
  next.head<2>() = root_mass.cwiseInverse().cwiseProduct(w_next);
  const double yaw_rate = damping.z() / mass.z();
  next.z() = std::exp(-yaw_rate * step_s) * velocity.z() +
             zeroOrderHoldGain(yaw_rate, step_s) * wrench.z() / mass.z();

  // Huge but finite inputs can still overflow; the caller then brakes as for NaN input.
  if (!next.allFinite()) return Input::Zero();
  return next.cwiseMax(-input_limit_).cwiseMin(input_limit_);
}

}  // namespace iwander_cbmpc
