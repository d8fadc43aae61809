// cbmpc_controller_node: init, construct, spin.
#include <ros/ros.h>

#include "controller_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "cbmpc_controller");
  iwander_cbmpc::ros_node::ControllerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  return 0;
}
