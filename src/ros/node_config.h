// Everything the controller node is configured with. Defaults come from the core's settings
// structs (one source of truth); the node's own defaults are written once here.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/perception/scan_fusion.h"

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
};

}  // namespace ros_node
}  // namespace iwander_cbmpc
