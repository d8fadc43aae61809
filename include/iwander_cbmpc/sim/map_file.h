// map_server maps (a YAML file and its PGM image) read into an OccupancyGrid.
//
// The YAML keys and their meaning are map_server's (ROS 1, mode trinary):
//   image: office.pgm          # required; relative to the YAML file's directory
//   resolution: 0.05           # required, > 0 [m per pixel]
//   origin: [x, y, yaw]        # required: the world pose of the image's lower-left pixel's
//                              # outer corner [m, m, rad]
//   occupied_thresh: 0.65      # required, in [0, 1]
//   free_thresh: 0.196         # required, in [0, occupied_thresh]
//   negate: 0                  # optional, 0 or 1 (map_server requires it; absent reads as 0)
//   mode: trinary              # optional; scale and raw are refused
// A pixel v (0..255 after scaling the PGM's maxval) has occupancy p = (255 - v) / 255, or
// p = v / 255 with negate: 1. As map_server reads it, p > occupied_thresh is occupied,
// p < free_thresh is free, anything else unknown. With map_saver's files (occupied 0, free
// 254, unknown 205, thresholds 0.65 and 0.196): black occupied, white free, its grey unknown.
//
// Unknown cells are solid for the simulator when unknown_is_occupied is set (the world file's
// default): a SLAM map's uncertain wall pixels and unexplored space then stay walls, and the
// simulator cannot invent free space the map does not show. Without it they are free, as a
// planner that treats unknown as traversable would see them.
//
// The image: binary (P5, maxval <= 255) or ASCII (P2, maxval <= 65535) PGM, row 0 at the top,
// at most 4096 x 4096 pixels. Any other format, a short file or a bad key throws
// WorldFileError naming the file and the problem.
#pragma once

#include <string>

#include "iwander_cbmpc/sim/occupancy_grid.h"

namespace iwander_cbmpc {
namespace sim {

/// Reads a map_server map (format above). Throws WorldFileError.
OccupancyGrid loadOccupancyMap(const std::string& map_yaml_path, bool unknown_is_occupied);

}  // namespace sim
}  // namespace iwander_cbmpc
