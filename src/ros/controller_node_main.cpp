// cbmpc_controller_node: init, construct, spin.
#include <ros/ros.h>

#include "controller_node.h"
#include "node_command_line.h"

namespace {

constexpr const char* kUsage =
    "usage: cbmpc_controller_node [--help] [ROS arguments...]\n"
    "The walker's controller: fuses the two LiDAR scans, reads the FT wrench (and odometry) and\n"
    "publishes cmd_vel from the CB-MPC (or the admittance baseline) every period, with markers\n"
    "and diagnostics. Topics and parameters: README.md, section \"On the walker (ROS 1)\"; the\n"
    "parameters are the private keys of config/cbmpc_controller.yaml.\n"
    "ROS remapping arguments (NAME:=VALUE, __name:=, _param:=) are accepted.\n";

}  // namespace

int main(int argc, char** argv) {
  if (const auto status = iwander_cbmpc::ros_node::exitStatusBeforeInit(
          argc, argv, "cbmpc_controller_node", kUsage)) {
    return *status;
  }
  ros::init(argc, argv, "cbmpc_controller");
  iwander_cbmpc::ros_node::ControllerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  return 0;
}
