#include "iwander_cbmpc/core/safe_envelope.h"

#include <algorithm>
#include <sstream>
#include <string>

namespace iwander_cbmpc {
namespace {

// NaN fails every comparison, so each check reads "holds".
void within(std::vector<SettingsViolation>& out, const std::string& key, double v, double lo,
            double hi, const char* unit, const char* why) {
  if (v >= lo && v <= hi) return;
  std::ostringstream os;
  os << "is " << v << ", outside the safe envelope [" << lo << ", " << hi << "] " << unit << ": "
     << why;
  out.push_back({key, os.str()});
}

}  // namespace

std::vector<SettingsViolation> checkSafeEnvelope(const CbmpcSettings& s, const WatchdogSettings& w,
                                                 double rate_hz) {
  std::vector<SettingsViolation> out;
  const OcpSettings& ocp = s.ocp;
  within(out, "rate_hz", rate_hz * ocp.step_s, 0.99, 1.01, "x 1 / ocp.step_s",
         "the loop must apply each input for the T the MPC planned it for");
  within(out, "footprint.half_length", s.footprint.half_length, 0.25, 1.0, "m",
         "a footprint smaller than the walker's frame lets the frame touch");
  within(out, "footprint.half_width", s.footprint.half_width, 0.25, 1.0, "m",
         "a footprint smaller than the walker's frame lets the frame touch");
  within(out, "ocp.safety_margin", ocp.safety_margin, 0.005, 0.2, "m",
         "without a margin, sampling and latency put points inside the footprint");
  within(out, "ocp.cbf_rate", ocp.cbf_rate, 1e-6, 1.0 / ocp.step_s, "1/s",
         "gamma T > 1 lets the sampled barrier jump past zero between steps");
  const double max_input[3] = {1.5, 1.5, 2.0};
  const char* input_keys[3] = {"ocp.input_limit[0]", "ocp.input_limit[1]", "ocp.input_limit[2]"};
  for (int d = 0; d < 3; ++d) {
    within(out, input_keys[d], ocp.input_limit[d], 1e-6, max_input[d], d < 2 ? "m/s" : "rad/s",
           "beyond the speeds of a walking aid");
  }
  // From the limit as the envelope caps it: an input limit beyond it is reported above.
  double stop_time = 0.0;
  for (int d = 0; d < 2; ++d) {
    stop_time = std::max(stop_time,
                         std::min(ocp.input_limit[d], max_input[d]) / s.braking.deceleration[d]);
  }
  within(out, "ocp.horizon_steps", ocp.horizon_steps * ocp.step_s, stop_time, 1e9, "s of horizon",
         "the horizon must see the stop from the input limit at the braking deceleration");
  within(out, "watchdog.scan_timeout_s", w.scan_timeout_s, 1e-6, 0.5, "s",
         "beyond it the walker moves on scans half a second old");
  within(out, "watchdog.wrench_timeout_s", w.wrench_timeout_s, 1e-6, 0.5, "s",
         "beyond it the walker follows a wrench half a second old");
  within(out, "watchdog.future_tolerance_s", w.future_tolerance_s, 0.0, 0.5, "s",
         "clocks further apart are a fault");
  within(out, "watchdog.min_valid_beam_fraction", w.min_valid_beam_fraction, 0.25, 1.0, "",
         "fewer valid beams sample surfaces too sparsely to call the LiDAR seeing");
  within(out, "watchdog.max_plausible_force", w.max_plausible_force, 1e-6, 1000.0, "N",
         "a person does not push a walker harder");
  within(out, "watchdog.max_plausible_torque", w.max_plausible_torque, 1e-6, 200.0, "N m",
         "a person does not turn a walker harder");
  return out;
}

}  // namespace iwander_cbmpc
