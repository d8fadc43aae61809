// Everything the controller node is configured with. Defaults come from the core's settings
// structs (one source of truth); the node's own defaults are written once here.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

namespace iwander_cbmpc {
namespace ros_node {

struct NodeConfig {
  std::string controller = "cbmpc";        ///< "cbmpc" (default) or "admittance" (the AC baseline)
  double rate_hz = 10.0;                   ///< control loop rate [Hz]; default 1 / T
  std::string base_frame = "base_link";    ///< centre of the footprint (REP 105)
  std::string odom_frame = "odom";         ///< fixed frame for the markers
  std::array<std::string, kLidarCount> lidar_frames{{"lidar_front_right", "lidar_rear_left"}};
  CbmpcSettings cbmpc;
  VariableAdmittanceSettings admittance_baseline;
  perception::FusionSettings fusion;
  WatchdogSettings watchdog;
  supervisor::SupervisorSettings supervisor;
  /// Test hook (off unless its probability is > 0): seeded solve delays, slept on the steady
  /// clock up to the deadline. Never on a walker with a person in it.
  supervisor::LatencyInjectionSettings solve_latency;
};

/// The settings that follow another one (parameter_loader.cpp applies this after reading the
/// keys; rate_hz follows ocp/step_s there, unless given): the AC baseline's admittance, the
/// fusion's footprint and point count are the CB-MPC's.
inline void applyDerivedSettings(NodeConfig& c) {
  c.admittance_baseline.admittance = c.cbmpc.admittance;
  c.fusion.footprint = c.cbmpc.footprint;
  c.fusion.max_points = c.cbmpc.ocp.max_obstacles;
}

/// The supervisor the node runs, from its configuration (the node and the fuzz harness that
/// mirrors it build it here, once).
inline supervisor::SupervisorConfig supervisorConfigOf(const NodeConfig& c,
                                                       supervisor::TimingMode timing) {
  supervisor::SupervisorConfig period;
  period.controller = c.controller == "cbmpc" ? supervisor::ControllerKind::kCbmpc
                                              : supervisor::ControllerKind::kAdmittance;
  period.cbmpc = c.cbmpc;
  period.admittance = c.admittance_baseline;
  period.fusion = c.fusion;
  period.watchdog = c.watchdog;
  period.supervisor = c.supervisor;
  period.latency_injection = c.solve_latency;
  period.timing = timing;
  return period;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
