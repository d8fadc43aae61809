// The paper's quantitative metrics (Sec. IV-C), computed from sampled time series.
//   E_L = int |F| ds / s                  linear energy per unit path   [N]
//   E_A = int |tau_z| |dtheta| / theta    angular energy per unit turn  [N m]
//   J_mean = mean_l sqrt(J_x^2 + J_y^2)   mean jerk of the base         [m/s^3]
//   P = Fx ux + Fy uy,  W+ = int P^+ dt / s,  W- = int P^- dt / s       [N]
// |F| is the planar force norm sqrt(Fx^2 + Fy^2); ds = |(ux, uy)| dt and |dtheta| = |omega| dt,
// so s and theta are the travelled path length and the total (unsigned) rotation. Integrals use
// the trapezoidal rule over the sample times. The jerk is the second finite difference of the
// body-frame velocity samples (the acceleration an IMU on the base would see, differentiated
// once more); J_mean averages over the L = samples - 2 jerk values.
#pragma once

#include <vector>

#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// One sample of a trial: time [s], user wrench (base frame), base velocity (body frame).
struct MetricSample {
  double time_s = 0.0;
  Wrench wrench = Wrench::Zero();
  Input velocity = Input::Zero();
};

struct TrialMetrics {
  double linear_energy = 0.0;   ///< E_L [N]; 0 when no path was travelled
  double angular_energy = 0.0;  ///< E_A [N m]; 0 when no rotation happened
  double mean_jerk = 0.0;       ///< J_mean [m/s^3]
  double positive_work = 0.0;   ///< W+ [N] (J per m)
  double negative_work = 0.0;   ///< W- [N], <= 0
  double path_length = 0.0;     ///< s [m]
  double rotation = 0.0;        ///< theta [rad]
  double duration = 0.0;        ///< last minus first sample time [s]
};

/// Throws std::invalid_argument on fewer than 2 samples, non-increasing times or non-finite
/// numbers.
TrialMetrics computeTrialMetrics(const std::vector<MetricSample>& samples);

}  // namespace iwander_cbmpc
