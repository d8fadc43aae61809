// The CB-MPC optimal control problem of paper Eq. (12), single shooting in the inputs.
//
//   J(u, s) = sum_{k=1..N} ||x_k - x_ref_k||_Q^2 + sum_{k=0..N-1} ||u_k - e u_ref_k||_R^2
//           + sum_{k=0..N-1} ||(d_k - 2 d_{k-1} + d_{k-2}) / T^2||_K^2,  d_k = u_k - f u_ref_k
//           + sum_{k=0..N-1} (rho_1 s_k + rho_2 s_k^2)                      (cost, Eq. (3))
//   x_0 = 0, x_{k+1} = x_k + T g(x_k, u_k)                                    (Eq. (2))
//   r_{k,i} = dh_{j*}/dt (x_k, u_k) + gamma (h_{j*}(x_k) - h_floor_i) + s_k >= 0,
//             j* = argmax_j h_j(x_k) at the very state checked                   (Eq. (12b))
//             (or, with RowFace::kLargestRow, the separating face with the largest row)
//   s_k >= 0,  |u_{k,d}| <= u_max_d
//
// e (effort_term) and f (jerk_term) are 0 (InputPenalty::kAbsolute, the paper's Eq. (3) read
// literally) or 1 (kReferenceDeviation). u_ref_k is the admittance model's velocity at the end
// of step k, in the body frame of pose k: the command that, held over step k, brings the base
// to the model's velocity when the model gets there (what the AC commands too); with a
// deviation term x_ref_k is the Euler rollout of u_ref (referenceInputs()). u_{-1}, u_{-2} are
// the last two applied commands, so k = 0, 1 of the jerk term reach into the past; there the
// deviation counts as none (u_ref_{-1} = u_{-1}, u_ref_{-2} = u_{-2}): the reference restarts
// every step (admittance_reference.h), so a deviation of an earlier step is not one from
// this reference, and carrying it over (as a trend for the second difference to continue)
// drove the walker backward, away from a wall it was pushed at. With e = f = 1, u = u_ref
// costs nothing: in free space the walker is its admittance model. The
// paper sums the tracking error from k = 0, where it is identically zero (x_0 = x_ref_0 =
// 0); we sum from k = 1 to N so that the final predicted pose is tracked too. The slack penalty is
// not in the paper: it says neither how the slack is weighted nor that it is shared by all
// points of a step; we use one slack per step as its Eq. (12b) writes.
#pragma once

#include <cstdint>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// The data of one OCP instance, all in the start frame (the base frame at this step).
struct OcpData {
  StateTrajectory reference;          ///< x_ref_0 .. x_ref_N (N + 1 poses, x_ref_0 = 0)
  Input previous_input = Input::Zero();   ///< u_{-1}, the command applied last step
  Input previous_input2 = Input::Zero();  ///< u_{-2}
  PointList obstacles;                ///< static points [m]
  /// h_floor per obstacle (same length as obstacles, or empty for all 0): 0 for a point that
  /// starts outside, h_0 < 0 for a point already inside the footprint (see footprint_cbf.h).
  std::vector<double> barrier_floor;
  /// Which face a row imposes. The default is the paper's and the benchmark's problem; the
  /// controller's step() uses OcpSettings::row_face.
  RowFace row_face = RowFace::kLargestValue;
  /// What R and K penalise (the defaults are the paper's literal terms, the benchmark's
  /// problem). With either term kReferenceDeviation, reference_inputs holds u_ref_0 ..
  /// u_ref_{N-1} (referenceInputs()).
  InputPenalty effort_term = InputPenalty::kAbsolute;
  InputPenalty jerk_term = InputPenalty::kAbsolute;
  InputSequence reference_inputs;
  /// With yaw_band >= 0, each step's yaw rate u_omega,k lies between 0 and
  /// yaw_rate_reference[k] (N values: the admittance reference's yaw rate), widened by yaw_band
  /// on both sides [rad/s], inside +-input_limit. Negative (the default, the paper's and the
  /// benchmark's problem): only the input limit.
  double yaw_band = -1.0;
  std::vector<double> yaw_rate_reference;

  /// What each of obstacles[i] stands for (perception/scan_fusion.h): a measured sample, a
  /// too-close near end (something within a LiDAR's range_min along a beam, placed 1 mm from
  /// the sensor) or a side-surface sample; same length as obstacles, or empty: all samples.
  /// Beyond a corner the kind decides which faces may hold the point (footprint_cbf.h).
  PointKinds point_kinds;

  double floorOf(std::size_t i) const { return barrier_floor.empty() ? 0.0 : barrier_floor[i]; }
  PointKind kindOf(std::size_t i) const {
    return point_kinds.empty() ? PointKind::kSample : point_kinds[i];
  }
};

/// The reference of the deviation terms from the admittance model's N velocities at steps
/// 1 .. N (start frame, admittanceReference()): inputs u_ref_k = Rot(-th_k) v_{k+1} and the
/// N + 1 poses x_k they reach under the OCP's own Euler rollout (x_0 = 0). The poses replace
/// the RK4 poses as x_ref, so that tracking, effort and jerk agree on one reference: the RK4
/// poses and these differ by the rectangle rule's error, at most T / 2 times the velocity
/// change over the horizon.
void referenceInputs(const InputSequence& velocities, double step_s, InputSequence& inputs,
                     StateTrajectory& poses);

/// Cached quantities of one rollout; reused by cost and row evaluations.
struct Rollout {
  StateTrajectory states;     ///< x_0 .. x_N
  std::vector<double> cos_theta;  ///< cos(theta_k), k = 0..N-1
  std::vector<double> sin_theta;
};

class OcpModel {
 public:
  OcpModel(const OcpSettings& ocp, const FootprintSettings& footprint);

  int horizon() const { return horizon_; }
  double step() const { return step_s_; }
  const OcpSettings& settings() const { return ocp_; }
  const FootprintCbf& cbf() const { return cbf_; }

  void computeRollout(const InputSequence& inputs, Rollout& rollout) const;

  /// J(u, s); when the gradient pointers are given, fills dJ/du (N inputs) and dJ/ds (N).
  double cost(const OcpData& data, const InputSequence& inputs, const std::vector<double>& slack,
              const Rollout& rollout, InputSequence* grad_inputs,
              std::vector<double>* grad_slack) const;

  /// Row value without slack for point p at step k with a given face:
  /// dh_face/dt + gamma (h_face(x_k) - h_floor).
  double row(const Rollout& rollout, const InputSequence& inputs, int k, const Point2& p, int face,
             double h_floor) const;

  /// The face whose row is imposed on point i of data at step k (data.row_face).
  int rowFace(const OcpData& data, const Rollout& rollout, const InputSequence& inputs, int k,
              std::size_t i) const;

  /// d row / d u_m for m = 0..k (entries m > k are zero and left untouched), written into
  /// grad[m] for m <= k.
  void rowGradient(const Rollout& rollout, const InputSequence& inputs, int k, const Point2& p,
                   int face, double h_floor, InputSequence& grad) const;

  /// The input box of step k: +-input_limit, narrowed for the yaw rate by data.yaw_band.
  void inputBounds(const OcpData& data, int k, Input& lower, Input& upper) const;

  /// Exact constraint violation of (u, s): the largest of the input box's violation, (-s)+ and
  /// (-(r_{k,i} + s_k))+ with the face of rowFace(). 0 when everything holds.
  double maxViolation(const OcpData& data, const InputSequence& inputs,
                      const std::vector<double>& slack, const Rollout& rollout) const;

 private:
  OcpSettings ocp_;
  FootprintCbf cbf_;
  int horizon_;
  double step_s_;
};

}  // namespace iwander_cbmpc
