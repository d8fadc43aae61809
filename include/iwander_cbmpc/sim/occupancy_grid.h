// An occupancy grid as a layer of the simulator's world: what the simulated LiDARs see and
// what the simulated base collides with on a building map, at a cost that does not grow with
// the map.
//
// Cells are squares of side `resolution` [m]; cell (col, row) spans [col, col + 1] x
// [row, row + 1] in cell units of the grid frame, whose origin (the outer corner of cell
// (0, 0)) sits at the world pose `origin` (x, y, yaw), as in nav_msgs/MapMetaData. Row 0 is
// the bottom row (smallest y), as in nav_msgs/OccupancyGrid; images read top row first are
// flipped by the map reader (map_file.h).
//
// Each cell is free, occupied or unknown (map_server's trinary reading). A cell is SOLID when
// occupied, or unknown with unknown_is_occupied; a solid cell is a solid square exactly as a
// box of World is, so the grid and the same cells as boxes give the same ray casts, clearances
// and collisions (test_occupancy_grid checks this on random poses and rays). Outside the grid
// nothing is solid.
//
// Costs: a ray cast visits the cells the ray crosses until the first solid one (Amanatides and
// Woo's traversal), jumping through open space by the chessboard distance to the nearest solid
// cell (precomputed at construction, one byte per cell); a clearance query looks at the
// cells near the footprint, growing the search square until a solid cell is found within it;
// a collision test looks only at the cells under the footprint. None depends on the number of
// solid cells in the map.
#pragma once

#include <cstdint>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {
namespace sim {

/// A cell's state with nav_msgs/OccupancyGrid's values.
enum class CellState : std::int8_t { kFree = 0, kOccupied = 100, kUnknown = -1 };

class OccupancyGrid {
 public:
  /// `cells` holds width * height states, row-major from the bottom row. Throws
  /// std::invalid_argument unless width, height >= 1, resolution > 0, the origin is finite and
  /// the size matches.
  OccupancyGrid(int width, int height, double resolution, const Eigen::Vector3d& origin,
                std::vector<CellState> cells, bool unknown_is_occupied);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  /// The world pose of the grid frame (the outer corner of cell (0, 0)) [m, m, rad].
  const Eigen::Vector3d& origin() const { return origin_; }
  bool unknownIsOccupied() const { return unknown_is_occupied_; }
  /// Row-major from the bottom row, as nav_msgs/OccupancyGrid's data.
  const std::vector<CellState>& cells() const { return cells_; }
  CellState state(int col, int row) const {
    return cells_[static_cast<std::size_t>(row) * width_ + col];
  }
  /// Occupied, or unknown when unknown cells count as occupied. False outside the grid.
  bool solid(int col, int row) const;
  /// Number of solid cells.
  std::size_t solidCount() const { return solid_count_; }
  /// Bytes held by the grid's cell arrays (the states and the distance transform).
  std::size_t memoryBytes() const;

  /// World-frame corners of a cell, counter-clockwise [m].
  std::vector<Point2> cellOutline(int col, int row) const;

  /// World's rayCast for this layer: the distance along origin + t direction (unit) to the
  /// first solid cell, t in [0, max_range] [m]; +inf when none; 0 from inside a solid cell.
  double rayCast(const Point2& origin, const Eigen::Vector2d& unit_direction,
                 double max_range) const;
  /// World's clearance for this layer: the signed distance from the footprint at `pose` to
  /// the solid cells [m]; +inf without solid cells. When they overlap it is <= 0, each solid
  /// cell counted as one box of World: minus the deepest penetration of a boundary point of the
  /// footprint into a cell or of a cell into the footprint.
  double clearance(const Eigen::Vector3d& pose, const FootprintSettings& footprint) const;
  /// True when the footprint at `pose` overlaps or touches a solid cell.
  bool collides(const Eigen::Vector3d& pose, const FootprintSettings& footprint) const;

 private:
  // World point -> continuous grid coordinates in cells.
  Eigen::Vector2d toGrid(const Point2& world) const;
  // Cells (inclusive ranges, clamped to the grid) that can hold a point within `margin` [m]
  // of the footprint at `pose`; false when that square misses the grid.
  bool cellRange(const Eigen::Vector3d& pose, const FootprintSettings& footprint, double margin,
                 int& col0, int& col1, int& row0, int& row1) const;
  // Smallest signed distance from the footprint to the solid cells of a range, skipping cells
  // whose centre bound cannot beat `best`.
  double rangeClearance(const Eigen::Vector3d& pose, const FootprintSettings& footprint,
                        int col0, int col1, int row0, int row1, double best) const;

  int width_;
  int height_;
  double resolution_;
  Eigen::Vector3d origin_;
  double cos_yaw_;
  double sin_yaw_;
  std::vector<CellState> cells_;
  // Per cell, the chessboard distance in cells to the nearest solid cell (0: solid), capped at
  // 255; row-major from the bottom row. Ray casts jump through free space with it.
  std::vector<std::uint8_t> free_run_;
  bool unknown_is_occupied_;
  std::size_t solid_count_ = 0;
};

}  // namespace sim
}  // namespace iwander_cbmpc
