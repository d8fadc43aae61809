#include "iwander_cbmpc/core/admittance_reference.h"

namespace iwander_cbmpc {
namespace {

// One RK4 step of p' = v, v' = (F - D v) / M, per axis (the axes are decoupled).
void rk4Step(const AdmittanceSettings& adm, const Wrench& f, double h, State& p, Input& v) {
  const Eigen::Array3d m = adm.mass.array();
  const Eigen::Array3d d = adm.damping.array();
  const Eigen::Array3d force = f.array();
  auto accel = [&](const Eigen::Array3d& vel) -> Eigen::Array3d { return (force - d * vel) / m; };
  const Eigen::Array3d v1 = v.array();
  const Eigen::Array3d a1 = accel(v1);
  const Eigen::Array3d v2 = v1 + 0.5 * h * a1;
  const Eigen::Array3d a2 = accel(v2);
  const Eigen::Array3d v3 = v1 + 0.5 * h * a2;
  const Eigen::Array3d a3 = accel(v3);
  const Eigen::Array3d v4 = v1 + h * a3;
  const Eigen::Array3d a4 = accel(v4);
  p.array() += h / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  v.array() += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace

void admittanceReference(const AdmittanceSettings& admittance, const Wrench& wrench,
                         const Input& initial_velocity, double step_s, int steps,
                         StateTrajectory& reference, InputSequence* velocities) {
  reference.resize(static_cast<std::size_t>(steps) + 1);
  if (velocities) velocities->resize(static_cast<std::size_t>(steps));
  State p = State::Zero();
  Input v = initial_velocity;
  reference[0] = p;
  for (int k = 0; k < steps; ++k) {
    rk4Step(admittance, wrench, step_s, p, v);
    reference[static_cast<std::size_t>(k) + 1] = p;
    if (velocities) (*velocities)[static_cast<std::size_t>(k)] = v;
  }
}

Input admittanceVelocity(const AdmittanceSettings& admittance, const Wrench& wrench,
                         const Input& initial_velocity, double step_s, int steps) {
  State p = State::Zero();
  Input v = initial_velocity;
  for (int k = 0; k < steps; ++k) rk4Step(admittance, wrench, step_s, p, v);
  return v;
}

}  // namespace iwander_cbmpc
