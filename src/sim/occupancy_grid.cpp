#include "iwander_cbmpc/sim/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "footprint_box.h"

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The first search square of a clearance query reaches this far beyond the footprint [m];
// it doubles until it holds a solid cell within its reach.
constexpr double kFirstSearchMargin = 0.5;

// Grid cell coordinates -> footprint body frame: body = A (col, row) + b.
struct CellToBody {
  Eigen::Matrix2d A;
  Eigen::Vector2d b;

  Point2 operator()(double col, double row) const { return A * Eigen::Vector2d(col, row) + b; }
};

}  // namespace

OccupancyGrid::OccupancyGrid(int width, int height, double resolution,
                             const Eigen::Vector3d& origin, std::vector<CellState> cells,
                             bool unknown_is_occupied)
    : width_(width),
      height_(height),
      resolution_(resolution),
      origin_(origin),
      cells_(std::move(cells)),
      unknown_is_occupied_(unknown_is_occupied) {
  if (width < 1 || height < 1 || !std::isfinite(resolution) || !(resolution > 0.0) ||
      !origin.allFinite()) {
    throw std::invalid_argument(
        "OccupancyGrid: width and height must be >= 1, resolution > 0, the origin finite");
  }
  if (cells_.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("OccupancyGrid: " + std::to_string(cells_.size()) +
                                " cells for " + std::to_string(width) + " x " +
                                std::to_string(height));
  }
  cos_yaw_ = std::cos(origin.z());
  sin_yaw_ = std::sin(origin.z());
  // The chessboard distance transform, two passes (Rosenfeld and Pfaltz): each pass takes the
  // neighbours it has already visited. Cells beyond the edge count as free.
  constexpr int kFar = 1 << 20;
  std::vector<int> d(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const bool s = cells_[i] == CellState::kOccupied ||
                   (unknown_is_occupied_ && cells_[i] == CellState::kUnknown);
    d[i] = s ? 0 : kFar;
    solid_count_ += s ? 1 : 0;
  }
  const auto at = [&](int col, int row) -> int {
    if (col < 0 || row < 0 || col >= width_ || row >= height_) return kFar;
    return d[static_cast<std::size_t>(row) * width_ + col];
  };
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      int& v = d[static_cast<std::size_t>(row) * width_ + col];
      v = std::min({v, at(col - 1, row - 1) + 1, at(col, row - 1) + 1, at(col + 1, row - 1) + 1,
                    at(col - 1, row) + 1});
    }
  }
  for (int row = height_ - 1; row >= 0; --row) {
    for (int col = width_ - 1; col >= 0; --col) {
      int& v = d[static_cast<std::size_t>(row) * width_ + col];
      v = std::min({v, at(col + 1, row + 1) + 1, at(col, row + 1) + 1, at(col - 1, row + 1) + 1,
                    at(col + 1, row) + 1});
    }
  }
  free_run_.resize(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    free_run_[i] = static_cast<std::uint8_t>(std::min(d[i], 255));
  }
}

bool OccupancyGrid::solid(int col, int row) const {
  if (col < 0 || row < 0 || col >= width_ || row >= height_) return false;
  return free_run_[static_cast<std::size_t>(row) * width_ + col] == 0;
}

std::size_t OccupancyGrid::memoryBytes() const {
  return cells_.capacity() * sizeof(CellState) + free_run_.capacity() * sizeof(std::uint8_t);
}

Eigen::Vector2d OccupancyGrid::toGrid(const Point2& world) const {
  const Eigen::Vector2d rel = world - origin_.head<2>();
  return Eigen::Vector2d(cos_yaw_ * rel.x() + sin_yaw_ * rel.y(),
                         -sin_yaw_ * rel.x() + cos_yaw_ * rel.y()) /
         resolution_;
}

std::vector<Point2> OccupancyGrid::cellOutline(int col, int row) const {
  const auto corner = [&](double c, double r) {
    const double x = c * resolution_;
    const double y = r * resolution_;
    return Point2(origin_.x() + cos_yaw_ * x - sin_yaw_ * y,
                  origin_.y() + sin_yaw_ * x + cos_yaw_ * y);
  };
  return {corner(col, row), corner(col + 1, row), corner(col + 1, row + 1), corner(col, row + 1)};
}

double OccupancyGrid::rayCast(const Point2& origin, const Eigen::Vector2d& unit_direction,
                              double max_range) const {
  // The ray in cell units: p + s dir, s = t / resolution.
  const Eigen::Vector2d p = toGrid(origin);
  const Eigen::Vector2d dir(cos_yaw_ * unit_direction.x() + sin_yaw_ * unit_direction.y(),
                            -sin_yaw_ * unit_direction.x() + cos_yaw_ * unit_direction.y());
  const double s_max = max_range / resolution_;
  // Clip to the grid's square [0, W] x [0, H] (slabs).
  const double size[2] = {static_cast<double>(width_), static_cast<double>(height_)};
  double s_in = 0.0;
  double s_out = kInf;
  for (int a = 0; a < 2; ++a) {
    if (dir[a] == 0.0) {
      if (p[a] < 0.0 || p[a] > size[a]) return kInf;
      continue;
    }
    double lo = (0.0 - p[a]) / dir[a];
    double hi = (size[a] - p[a]) / dir[a];
    if (lo > hi) std::swap(lo, hi);
    s_in = std::max(s_in, lo);
    s_out = std::min(s_out, hi);
  }
  if (s_in > s_out || s_in > s_max) return kInf;

  // Amanatides and Woo's traversal, cell by cell near solid cells; where the chessboard
  // distance k of the current cell is >= 3, every cell within k - 1 of it is free, so the ray
  // jumps k - 1 cells of length at once and the traversal restarts from where it lands.
  int cell[2];
  int step[2];
  double s_next[2];   // s at which the ray crosses into the next cell along each axis
  double s_delta[2];  // s between two such crossings
  const int last[2] = {width_ - 1, height_ - 1};
  for (int a = 0; a < 2; ++a) {
    step[a] = dir[a] > 0.0 ? 1 : dir[a] < 0.0 ? -1 : 0;
    s_delta[a] = step[a] != 0 ? 1.0 / std::abs(dir[a]) : kInf;
  }
  const auto enter = [&](double at) {
    for (int a = 0; a < 2; ++a) {
      cell[a] = std::clamp(static_cast<int>(std::floor(p[a] + at * dir[a])), 0, last[a]);
      s_next[a] = step[a] > 0   ? (cell[a] + 1 - p[a]) / dir[a]
                  : step[a] < 0 ? (cell[a] - p[a]) / dir[a]
                                : kInf;
    }
  };
  const double s_end = std::min(s_max, s_out);
  double s = s_in;
  enter(s);
  while (true) {
    const int k = free_run_[static_cast<std::size_t>(cell[1]) * width_ + cell[0]];
    if (k == 0) return std::max(s, 0.0) * resolution_;
    if (k >= 3) {
      s += k - 1;
      if (s > s_end) return kInf;
      enter(s);
      continue;
    }
    const int a = s_next[0] < s_next[1] ? 0 : 1;
    s = s_next[a];
    if (s > s_end) return kInf;
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] > last[a]) return kInf;
    s_next[a] += s_delta[a];
  }
}

bool OccupancyGrid::cellRange(const Eigen::Vector3d& pose, const FootprintSettings& footprint,
                              double margin, int& col0, int& col1, int& row0,
                              int& row1) const {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  Eigen::Vector2d lo(kInf, kInf);
  Eigen::Vector2d hi(-kInf, -kInf);
  for (const double bx : {-footprint.half_length, footprint.half_length}) {
    for (const double by : {-footprint.half_width, footprint.half_width}) {
      const Eigen::Vector2d g =
          toGrid(Point2(pose.x() + c * bx - s * by, pose.y() + s * bx + c * by));
      lo = lo.cwiseMin(g);
      hi = hi.cwiseMax(g);
    }
  }
  // Every point within `margin` of the footprint lies in its bounding square grown by margin.
  const double m = margin / resolution_;
  const double x0 = std::floor(lo.x() - m), x1 = std::floor(hi.x() + m);
  const double y0 = std::floor(lo.y() - m), y1 = std::floor(hi.y() + m);
  if (x1 < 0.0 || y1 < 0.0 || x0 > width_ - 1 || y0 > height_ - 1) return false;
  col0 = static_cast<int>(std::max(x0, 0.0));
  col1 = static_cast<int>(std::min(x1, width_ - 1.0));
  row0 = static_cast<int>(std::max(y0, 0.0));
  row1 = static_cast<int>(std::min(y1, height_ - 1.0));
  return true;
}

double OccupancyGrid::rangeClearance(const Eigen::Vector3d& pose,
                                     const FootprintSettings& footprint, int col0, int col1,
                                     int row0, int row1, double best) const {
  const geometry::Box box{footprint.half_length, footprint.half_width};
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  // body = R(-theta) (origin + R(yaw) res (col, row) - position)
  const Eigen::Matrix2d r_body = (Eigen::Matrix2d() << c, s, -s, c).finished();
  const Eigen::Matrix2d r_grid =
      (Eigen::Matrix2d() << cos_yaw_, -sin_yaw_, sin_yaw_, cos_yaw_).finished();
  const CellToBody to_body{resolution_ * r_body * r_grid,
                           r_body * (origin_.head<2>() - pose.head<2>())};
  // A cell's points lie within half its diagonal of its centre.
  const double half_diagonal = 0.5 * std::sqrt(2.0) * resolution_;
  std::vector<Point2> outline(4);
  for (int row = row0; row <= row1; ++row) {
    const std::uint8_t* free_run_row = &free_run_[static_cast<std::size_t>(row) * width_];
    for (int col = col0; col <= col1; ++col) {
      if (free_run_row[col] != 0) continue;
      // Bound from the centre: apart, the distance is at least the centre's less half the
      // diagonal; overlapping, no point of the cell is deeper than the centre plus it.
      const Point2 centre = to_body(col + 0.5, row + 0.5);
      const double centre_distance = box.pointDistance(centre);
      const double bound = centre_distance > 0.0 ? centre_distance - half_diagonal
                                                 : -(box.depth(centre) + half_diagonal);
      if (bound >= best) continue;
      outline[0] = to_body(col, row);
      outline[1] = to_body(col + 1, row);
      outline[2] = to_body(col + 1, row + 1);
      outline[3] = to_body(col, row + 1);
      best = std::min(best, geometry::outlineSignedDistance(outline, true, box));
    }
  }
  return best;
}

double OccupancyGrid::clearance(const Eigen::Vector3d& pose,
                                const FootprintSettings& footprint) const {
  if (solid_count_ == 0) return kInf;
  double best = kInf;
  for (double margin = std::max(kFirstSearchMargin, 2.0 * resolution_);; margin *= 2.0) {
    int col0 = 0, col1 = 0, row0 = 0, row1 = 0;
    const bool overlaps = cellRange(pose, footprint, margin, col0, col1, row0, row1);
    if (overlaps) best = rangeClearance(pose, footprint, col0, col1, row0, row1, best);
    // Every solid cell within `margin` has been looked at: a nearer one cannot exist.
    if (best <= margin) return best;
    if (overlaps && col0 == 0 && row0 == 0 && col1 == width_ - 1 && row1 == height_ - 1) {
      return best;
    }
  }
}

bool OccupancyGrid::collides(const Eigen::Vector3d& pose,
                             const FootprintSettings& footprint) const {
  if (solid_count_ == 0) return false;
  int col0 = 0, col1 = 0, row0 = 0, row1 = 0;
  if (!cellRange(pose, footprint, 2.0 * kContactTolerance, col0, col1, row0, row1)) return false;
  // Within the footprint's square, the first touching cell decides; rangeClearance with
  // best = tolerance skips every cell whose centre bound already clears it.
  return rangeClearance(pose, footprint, col0, col1, row0, row1, 2.0 * kContactTolerance) <=
         kContactTolerance;
}

}  // namespace sim
}  // namespace iwander_cbmpc
