// RViz markers of a simulator world, in its fixed frame: each obstacle's outline (light grey:
// walls as line segments, boxes and polygons as closed line strips, circles as cylinders), the
// goal B as a blue sphere, the sighted user's route as a dashed blue path and, once the trial
// has ended, its outcome as green text ("reached B in 17.8 s"). Published latched at the
// start and again at the end: the world does not move. Every marker has a unique (ns, id) and a
// valid quaternion. A world's occupancy grid goes to RViz as a nav_msgs/OccupancyGrid instead
// (worldMap): a map of a million cells is one message, not a million markers.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace ros_node {

/// `outcome`: the trial's end as one line, or empty while it runs; drawn at `outcome_at` (the
/// simulator puts it at the walker's right, clear of the controller's status text at its left).
visualization_msgs::MarkerArray worldMarkers(const sim::WorldFile& world, const std::string& frame,
                                             const ros::Time& stamp,
                                             const std::string& outcome = "",
                                             const Point2& outcome_at = Point2::Zero());

/// The grid as nav_msgs/OccupancyGrid in `frame`: the same cells, origin and resolution, each
/// cell 0 (free), 100 (occupied) or -1 (unknown), as map_server would publish the map file.
nav_msgs::OccupancyGrid worldMap(const sim::OccupancyGrid& grid, const std::string& frame,
                                 const ros::Time& stamp);

}  // namespace ros_node
}  // namespace iwander_cbmpc
