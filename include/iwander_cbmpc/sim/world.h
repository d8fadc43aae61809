// A 2D world of static obstacles for the ROS-free simulator: what the simulated
// LiDARs see (ray casts) and what the simulated base collides with (exact rectangle tests).
//
// Obstacles are SOLID: circles, boxes (axis-aligned or rotated), simple polygons (convex or
// concave, either winding) and wall segments (thickness 0: an ideal line; thickness t > 0: a
// rectangle of width t centred on the segment, not extended past its ends), and the solid
// cells of occupancy grids (occupancy_grid.h), mixed freely. Shapes are searched one by one
// (a world of a few dozen); a grid answers from the cells near the query, so a building map
// costs what a handful of shapes does. Everything is in
// the world frame [m, rad]; the walker's footprint is the rectangle of FootprintSettings
// centred on the pose (x, y, theta), as in core/footprint_cbf.h.
//
// Touching counts as contact: a footprint that touches an obstacle collides, and a ray that
// grazes a circle or runs along an edge hits it. Both hold to kContactTolerance, because an
// edge lying exactly on a wall is only "exactly" so up to the rounding of the pose transform.
//
// World file (YAML, loaded by loadWorldFile / parseWorldFile):
//
//   name: front_obstacle              # required, non-empty string
//   start: [0.0, 0.0, 0.0]            # required: walker pose x, y, theta [m, m, rad]
//   goal: [5.0, 0.0]                  # optional: point B [m]
//   route: [[2.0, 0.0], [5.0, 0.0]]   # optional: the sighted user's waypoints from start to
//                                     # B [m]; needs goal, and its last point is the goal
//   obstacles:                        # optional (an empty world): a sequence of maps
//     - {type: box, center: [2.5, 0.0], size: [0.4, 1.0], yaw: 0.0}  # size: full x, y extent
//                                                                   # [m] before yaw [rad];
//                                                                   # yaw optional, default 0
//     - {type: circle, center: [1.0, 1.0], radius: 0.2}              # [m]
//     - {type: polygon, points: [[0, 0], [1, 0], [1, 1]]}            # >= 3 vertices [m], simple
//     - {type: wall, from: [0, -0.65], to: [12, -0.65], thickness: 0.0}  # thickness optional [m]
//   map: office.yaml                  # optional: a map_server map (map_file.h), relative to
//                                     # the world file; unknown cells are solid. Or:
//   map: {file: office.yaml, unknown_is_occupied: false}   # unknown cells free
//
// Every entry is validated: a missing or unknown key, a value of the wrong shape, a non-finite
// number, a non-positive size or radius, a zero-length wall or a degenerate polygon throws
// WorldFileError whose message names the file and the entry (e.g. "obstacles[2] (box)").
// Unknown keys are errors rather than ignored, so a typo ("raduis") cannot silently give a
// different world.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/sim/occupancy_grid.h"

namespace iwander_cbmpc {
namespace sim {

/// A pose in the world frame [m, m, rad].
using WorldPose = Eigen::Vector3d;

/// Distance below which two shapes are in contact and a ray grazes a shape [m].
constexpr double kContactTolerance = 1e-9;

enum class ObstacleType { kCircle, kBox, kPolygon, kWall };

/// One obstacle. Boxes and thick walls are stored as their four corners (a closed outline);
/// a thin wall is an open outline of two points.
struct Obstacle {
  ObstacleType type = ObstacleType::kPolygon;
  Point2 center = Point2::Zero();  ///< circles only [m]
  double radius = 0.0;             ///< circles only [m]
  std::vector<Point2> outline;     ///< world-frame vertices [m]
  bool closed = true;              ///< false: outline is a segment without interior
};

class World {
 public:
  /// Adds a circle; throws std::invalid_argument unless radius > 0 and everything is finite.
  void addCircle(const Point2& center, double radius);
  /// Adds a box of full extents size_x, size_y [m] centred at `center`, rotated by yaw [rad].
  void addBox(const Point2& center, double size_x, double size_y, double yaw = 0.0);
  /// Adds a simple polygon (>= 3 vertices, non-zero area; convex or concave).
  void addPolygon(const std::vector<Point2>& points);
  /// Adds a wall from `from` to `to`; thickness 0 is a line [m].
  void addWall(const Point2& from, const Point2& to, double thickness = 0.0);

  /// Adds an occupancy grid layer (its solid cells are obstacles).
  void addGrid(OccupancyGrid grid);

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const std::vector<OccupancyGrid>& grids() const { return grids_; }

  /// Distance along the ray origin + t direction (direction need not be unit, must be non-zero)
  /// to the first obstacle surface, t in [0, max_range] [m]; +inf when nothing is hit within
  /// max_range. An origin inside or on a solid obstacle gives 0: the first material is there.
  double rayCast(const Point2& origin, const Eigen::Vector2d& direction,
                 double max_range = std::numeric_limits<double>::infinity()) const;

  /// True when the footprint at `pose` overlaps or touches any obstacle. Throws
  /// std::invalid_argument for a non-finite pose.
  bool collides(const WorldPose& pose, const FootprintSettings& footprint) const;

  /// Smallest distance from the footprint at `pose` to any obstacle [m]; +inf in an empty world.
  /// When they overlap it is <= 0: minus the deepest penetration of a boundary point of one
  /// shape into the other (0 when they only touch; each solid cell of a grid counts as one box).
  /// `nearest`, when given, receives the index of the obstacle attaining it: i < the number of
  /// shapes for obstacles()[i], the number of shapes + g for grids()[g]; -1 in an empty world.
  /// Throws std::invalid_argument for a non-finite pose.
  double clearance(const WorldPose& pose, const FootprintSettings& footprint,
                   int* nearest = nullptr) const;

 private:
  std::vector<Obstacle> obstacles_;
  std::vector<OccupancyGrid> grids_;
};

/// A malformed world file; what() names the file and the entry.
class WorldFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The contents of a world file.
struct WorldFile {
  std::string name;
  WorldPose start = WorldPose::Zero();  ///< walker start [m, m, rad]
  bool has_goal = false;
  Point2 goal = Point2::Zero();         ///< point B [m], valid when has_goal
  std::vector<Point2> route;            ///< sighted waypoints ending at goal; may be empty
  World world;
};

/// What a sighted user sees ahead: how far [m] the footprint at `pose` can translate along the
/// world direction `direction` (non-zero) before touching an obstacle, up to max_range (+inf
/// beyond). Measured with rays from the faces that lead the motion, sampled every 5 cm and at
/// the corners: an obstacle thinner than 5 cm between two rays can be missed.
double clearanceAhead(const World& world, const FootprintSettings& footprint,
                      const WorldPose& pose, const Eigen::Vector2d& direction,
                      double max_range = 5.0);

/// The same task walked the other way: starts at B facing the first waypoint back (or A),
/// ends at A, route reversed. Throws std::invalid_argument when the world has no goal.
WorldFile reversed(const WorldFile& file);

/// Reads and validates a world file (format above); throws WorldFileError. A relative `map`
/// path is taken from the world file's directory.
WorldFile loadWorldFile(const std::string& path);

/// The same from YAML text; `source` names it in error messages, a relative `map` path is
/// taken from `base_dir` (the working directory when empty).
WorldFile parseWorldFile(const std::string& yaml_text, const std::string& source,
                         const std::string& base_dir = "");


}  // namespace sim
}  // namespace iwander_cbmpc
