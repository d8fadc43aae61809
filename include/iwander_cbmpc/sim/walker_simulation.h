// One trial in the simulator, without ROS: a simulated user pushes the walker through a world;
// both LiDARs are ray-cast at 40 Hz, fused (perception/scan_fusion.h) and handed to the
// controller every period T; the base integrates the command with its acceleration limits and
// counts collisions. The same loop serves the demo, the tests and (issue 5) the protocol runner.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {

enum class ControllerKind { kCbmpc, kAdmittance };
const char* toString(ControllerKind kind);

struct TrialSettings {
  ControllerKind controller = ControllerKind::kCbmpc;
  CbmpcSettings cbmpc;                      ///< also the AC's footprint, limits and period
  VariableAdmittanceSettings admittance;    ///< the AC baseline
  SimulatedUserSettings user;
  OmniBaseSettings base;                    ///< the drive's acceleration limits and contacts
  /// Sighted users follow these (world frame); empty: a blindfolded user pushing toward the
  /// world's goal B.
  std::vector<Point2> waypoints;
  std::uint32_t seed = 1;                   ///< LiDAR noise and user noise
  double timeout_s = 40.0;                  ///< give up after this much simulated time [s]
  double start_time_s = 1000.0;             ///< nothing may depend on time starting at zero [s]
};

struct TrialResult {
  bool reached_goal = false;
  double duration_s = 0.0;        ///< until the goal was reached, or the timeout
  int collisions = 0;             ///< new contacts of the footprint with the world
  double min_clearance = 0.0;     ///< footprint to world over the trial [m]
  double max_slack = 0.0;
  int fallbacks = 0;              ///< CB-MPC braking fallbacks
  std::string last_fallback;      ///< reason and message of the last one
  double path_length = 0.0;       ///< [m]
  std::vector<double> solve_times_ms;
  std::vector<WorldPose> trajectory;  ///< one pose per control period
};

/// Throws std::invalid_argument if the world has no goal for a blindfolded user, or on invalid
/// settings.
TrialResult runTrial(const WorldFile& world, const TrialSettings& settings);

}  // namespace sim
}  // namespace iwander_cbmpc
