// The variable-admittance baseline (AC) of paper Sec. III-E, with the correction of
// paper/NOTES.md: the extra damping is a sum of unit projections onto the obstacle directions,
//   D = D_adm + dD,  dD = sum_i alpha_i dp_hat_i dp_hat_i^T                  (planar 2x2 block)
//   alpha_i = D_max w_d(d_i) g_dir,  g_dir = max(0, u_hat^T dp_hat_i),
//   w_d(d) = 1 for d <= d_min, (d_0 - d) / (d_0 - d_min) for d_min < d < d_0, 0 for d >= d_0.
// The paper prints dp_i dp_hat_i^T, which carries metres and is not symmetric.
// dp_i is the obstacle point relative to the base centre (as in the paper); d_i is its
// Euclidean distance to the footprint rectangle (the paper's d_min = 0.1 m is only reachable
// when measured from the footprint, not from the centre). u_hat is the direction of the
// current planar velocity; at rest (|u| below 1e-6 m/s) g_dir = 0 and no damping is added.
// The yaw channel keeps its nominal damping.
//
// Which points are "obstacles" the paper does not say; it sums over each detected obstacle and
// speaks of the distance to the closest one. Summing over every LiDAR point instead makes dD
// scale with how many points the thinning keeps on one box face (20 points within d_min give
// 20 D_max = 8000 N s/m, so a 30 N push creeps at 4 mm/s and never reaches the box). Points are
// therefore grouped into obstacles by single linkage at obstacle_cluster_gap, and each obstacle
// adds the term of its point nearest the footprint (dp_i, d_i of that point).
//
// The model M vdot + D v = F is advanced over one period exactly, with D and F held over the
// period (zero-order hold): v_{k+1} = F/D + exp(-T M^-1 D) (v_k - F/D) per channel, the planar
// block through the eigen-decomposition of M^(-1/2) D M^(-1/2). So in free space the AC is its
// continuous model M, D sampled, as paper Eq. (1) describes it; and it is stable for any D
// (explicit Euler is unstable at D_max = 400, M = 20, T = 0.1: T D / M = 2). Implicit Euler,
// (M + T D) v' = M v + T F, would be stable too, but its pole 1 / (1 + T D / M) is the exact
// pole of a heavier mass T D / ln(1 + T D / M): 20.98 kg for M = D = 20 at T = 0.1 s.
#pragma once

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

class VariableAdmittance {
 public:
  /// `settings` must pass validate(); throws std::invalid_argument otherwise.
  VariableAdmittance(const VariableAdmittanceSettings& settings, const FootprintSettings& footprint,
                     const Eigen::Vector3d& input_limit);

  /// dD (2x2, [N s/m]) for the planar velocity `velocity` and the points (base frame).
  Eigen::Matrix2d extraDamping(const Input& velocity, const PointList& obstacles) const;

  /// One period T: the next command from the current one, the wrench and the points.
  /// Non-finite input gives a zero command (the caller brakes). The result is clipped to
  /// +-input_limit per channel.
  Input step(const Input& velocity, const Wrench& wrench, const PointList& obstacles,
             double step_s) const;

 private:
  VariableAdmittanceSettings settings_;
  FootprintSettings footprint_;
  Eigen::Vector3d input_limit_;
};

}  // namespace iwander_cbmpc
