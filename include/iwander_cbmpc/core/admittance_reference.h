// The user's intended motion: admittance model of paper Eq. (1),
//   M xdd + D xd = F_ext,   M, D diagonal in (x, y, theta),
// integrated with classical RK4 for N steps of T with the wrench held constant.
//
// Frames and initial condition (the paper leaves both open):
//  - F_ext = [Fx, Fy, tau_z] is the FT-sensor wrench already mapped into the base frame at the
//    current control step, and is held constant in that (start) frame over the horizon.
//  - The integration starts at pose 0 with the velocity the caller gives: the controller gives
//    the robot's CURRENT velocity (base frame), except for a yaw rate that nothing holds
//    (CbmpcController::yawFollowsModel). Starting from the last reference velocity everywhere
//    would let the reference wind up behind an obstacle at which the CBF holds the robot, and
//    the walker would lurch when released.
#pragma once

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// Poses x_ref_0 .. x_ref_N (x_ref_0 = 0) of the admittance reference. Returns N + 1 states;
/// with `velocities`, also the model's velocities at steps 1 .. N (start frame, N entries).
void admittanceReference(const AdmittanceSettings& admittance, const Wrench& wrench,
                         const Input& initial_velocity, double step_s, int steps,
                         StateTrajectory& reference, InputSequence* velocities = nullptr);

/// The admittance velocity after `steps` RK4 steps of `step_s` from `initial_velocity`.
Input admittanceVelocity(const AdmittanceSettings& admittance, const Wrench& wrench,
                         const Input& initial_velocity, double step_s, int steps);

}  // namespace iwander_cbmpc
