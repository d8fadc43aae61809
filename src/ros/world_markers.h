// RViz markers of a simulator world, in its fixed frame: each obstacle's outline (walls as
// line segments, boxes and polygons as closed line strips, circles as cylinders), the goal B
// as a sphere and the sighted user's route as a dashed path. Published once, latched: the world
// does not move. Every marker has a unique (ns, id) and a valid quaternion.
#pragma once

#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace ros_node {

visualization_msgs::MarkerArray worldMarkers(const sim::WorldFile& world, const std::string& frame,
                                             const ros::Time& stamp);

}  // namespace ros_node
}  // namespace iwander_cbmpc
