// The command line of a node before ros::init: ROS arguments (anything with ":=", e.g.
// __name:=foo, scan:=/x, _param:=1) are left to ros::init; --help / -h print the node's usage
// without contacting a master; any other argument is a usage error.
#pragma once

#include <ros/init.h>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace iwander_cbmpc {
namespace ros_node {

// The exit status when the command line ends the node before it starts (0 after --help, 2 on an
// unknown argument), nothing when the node should start.
inline std::optional<int> exitStatusBeforeInit(int argc, char** argv, const char* name,
                                               const char* usage) {
  std::vector<std::string> args;  // argv[0] and every argument that is not a ROS argument
  ros::removeROSArgs(argc, argv, args);
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
  }
  if (args.size() > 1) {
    std::fprintf(stderr, "%s: unknown argument %s\n%s", name, args[1].c_str(), usage);
    return 2;
  }
  return std::nullopt;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
