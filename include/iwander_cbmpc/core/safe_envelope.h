// The settings a walker with a person in it may run with. validate() of each settings struct
// accepts whatever the algorithms can compute with (the C API and the benchmarks serve
// research); this envelope is narrower and the controller node refuses to arm outside it.
// Each bound and its reason:
//
//   rate_hz * ocp.step_s in [0.99, 1.01]   the MPC applies each input for T: a loop at another
//                                          rate applies it for longer (or shorter) than planned
//   footprint half_length, half_width      a trunk-support walker (paper 0.9 m x 0.8 m); a
//     in [0.25, 1.0] m                     footprint smaller than the frame lets the frame touch
//   ocp.safety_margin in [0.005, 0.2] m    0 lets sampling and latency put points inside
//   ocp.cbf_rate in (0, 1 / ocp.step_s]    gamma T > 1: the sampled barrier may jump past zero
//                                          between two steps (paper: typical 0.2 .. 1.5 1/s)
//   ocp.input_limit <= (1.5, 1.5, 2.0)     beyond a walking aid's speeds [m/s, m/s, rad/s]
//   ocp.horizon_steps * ocp.step_s >=      the horizon sees at least the stop from the input
//     max(input_limit_xy / deceleration_xy) limit at the braking deceleration
//   watchdog scan/wrench timeouts <= 0.5 s beyond, the walker moves on inputs half a second old
//   watchdog future_tolerance_s <= 0.5 s
//   watchdog min_valid_beam_fraction       fewer valid beams than a quarter leave surfaces
//     >= 0.25                              sampled too sparsely to call the LiDAR seeing
//   watchdog max_plausible_force <= 1000 N,  a person does not push a walker harder
//     max_plausible_torque <= 200 N m
// Not bounded here: solver.max_solve_time_s (the tests give the solver 2 s on purpose: safety
// tests must not depend on CPU timing).
#pragma once

#include <vector>

#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/settings.h"

namespace iwander_cbmpc {

/// Every setting outside the envelope, keyed as validate() keys them ("ocp.cbf_rate",
/// "watchdog.scan_timeout_s", "rate_hz"), each with the bound it breaks.
std::vector<SettingsViolation> checkSafeEnvelope(const CbmpcSettings& settings,
                                                 const WatchdogSettings& watchdog, double rate_hz);

}  // namespace iwander_cbmpc
