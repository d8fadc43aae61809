// Loads NodeConfig from the node's private parameters as a table: every key has one type and
// one destination; a key of the wrong type, a key that is not in the table, or a bound that the
// settings' validate() rejects leaves the node unarmed with the reasons listed. Keys that are
// absent keep their defaults (roscpp's nh.param() would silently take the default on a wrong
// type; this loader does not).
#pragma once

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "node_config.h"

namespace iwander_cbmpc {
namespace ros_node {

struct LoadResult {
  NodeConfig config;
  std::vector<std::string> errors;       ///< empty: the node may arm
  std::vector<std::string> effective;    ///< "key = value" for every table entry, for the log
};

LoadResult loadNodeConfig(const ros::NodeHandle& private_nh);

}  // namespace ros_node
}  // namespace iwander_cbmpc
