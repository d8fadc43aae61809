#include "iwander_cbmpc/sim/world.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "footprint_box.h"
#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/sim/map_file.h"
#include "yaml_reading.h"

namespace iwander_cbmpc {
namespace sim {

using namespace geometry;
using namespace yaml_reading;

namespace {

double polygonArea(const std::vector<Point2>& points) {
  double area = 0.0;
  for (std::size_t i = 0, j = points.size() - 1; i < points.size(); j = i++) {
    area += cross(points[j], points[i]);
  }
  return 0.5 * area;
}

bool segmentsCross(const Point2& p0, const Point2& p1, const Point2& q0, const Point2& q1) {
  const double d1 = cross(p1 - p0, q0 - p0);
  const double d2 = cross(p1 - p0, q1 - p0);
  const double d3 = cross(q1 - q0, p0 - q0);
  const double d4 = cross(q1 - q0, p1 - q0);
  return ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
         ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0));
}

std::vector<Point2> rectangle(const Point2& center, const Eigen::Vector2d& axis, double half_x,
                              double half_y) {
  const Eigen::Vector2d normal(-axis.y(), axis.x());
  return {center + half_x * axis + half_y * normal, center - half_x * axis + half_y * normal,
          center - half_x * axis - half_y * normal, center + half_x * axis - half_y * normal};
}

// Signed distance of one shape to the footprint at `pose`; `body` is scratch space.
double shapeSignedDistance(const Obstacle& o, const WorldPose& pose, const Box& box,
                           std::vector<Point2>& body) {
  if (o.type == ObstacleType::kCircle) {
    return circleSignedDistance(FootprintCbf::bodyFramePoint(pose, o.center), o.radius, box);
  }
  body.clear();
  for (const Point2& p : o.outline) body.push_back(FootprintCbf::bodyFramePoint(pose, p));
  return outlineSignedDistance(body, o.closed, box);
}

}  // namespace

void World::addCircle(const Point2& center, double radius) {
  if (!allFinite(center) || !std::isfinite(radius) || radius <= 0.0) {
    throw std::invalid_argument("circle: center must be finite and radius > 0");
  }
  Obstacle o;
  o.type = ObstacleType::kCircle;
  o.center = center;
  o.radius = radius;
  obstacles_.push_back(o);
}

void World::addBox(const Point2& center, double size_x, double size_y, double yaw) {
  if (!allFinite(center) || !std::isfinite(size_x) || !std::isfinite(size_y) ||
      !std::isfinite(yaw) || size_x <= 0.0 || size_y <= 0.0) {
    throw std::invalid_argument("box: center and yaw must be finite and both sizes > 0");
  }
  Obstacle o;
  o.type = ObstacleType::kBox;
  o.center = center;
  o.outline = rectangle(center, Eigen::Vector2d(std::cos(yaw), std::sin(yaw)), 0.5 * size_x,
                        0.5 * size_y);
  obstacles_.push_back(o);
}

void World::addPolygon(const std::vector<Point2>& points) {
  if (points.size() < 3) throw std::invalid_argument("polygon: needs at least 3 points");
  for (const Point2& p : points) {
    if (!allFinite(p)) throw std::invalid_argument("polygon: points must be finite");
  }
  if (std::abs(polygonArea(points)) < 1e-12) {
    throw std::invalid_argument("polygon: zero area (collinear points)");
  }
  // The inside test and the depth need a simple outline: no two edges may cross.
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (segmentsCross(points[i], points[(i + 1) % n], points[j], points[(j + 1) % n])) {
        throw std::invalid_argument("polygon: edges " + std::to_string(i) + " and " +
                                    std::to_string(j) + " cross (not a simple polygon)");
      }
    }
  }
  Obstacle o;
  o.type = ObstacleType::kPolygon;
  o.outline = points;
  obstacles_.push_back(o);
}

void World::addWall(const Point2& from, const Point2& to, double thickness) {
  if (!allFinite(from) || !allFinite(to) || !std::isfinite(thickness) || thickness < 0.0) {
    throw std::invalid_argument("wall: ends must be finite and thickness >= 0");
  }
  const double length = (to - from).norm();
  if (length <= 0.0) throw std::invalid_argument("wall: from and to coincide");
  Obstacle o;
  o.type = ObstacleType::kWall;
  if (thickness == 0.0) {
    o.outline = {from, to};
    o.closed = false;
  } else {
    o.outline = rectangle(0.5 * (from + to), (to - from) / length, 0.5 * length, 0.5 * thickness);
  }
  obstacles_.push_back(o);
}

double World::rayCast(const Point2& origin, const Eigen::Vector2d& direction,
                      double max_range) const {
  const double norm = direction.norm();
  if (!(norm > 0.0) || !allFinite(origin)) {
    throw std::invalid_argument("World::rayCast: direction must be non-zero, origin finite");
  }
  const Eigen::Vector2d d = direction / norm;
  double best = kInf;
  for (const OccupancyGrid& g : grids_) {
    best = std::min(best, g.rayCast(origin, d, std::min(best, max_range)));
    if (best == 0.0) return 0.0;
  }
  for (const Obstacle& o : obstacles_) {
    if (o.type == ObstacleType::kCircle) {
      // |m + t d|^2 = r^2 with m = origin - center.
      const Eigen::Vector2d m = origin - o.center;
      const double c = m.squaredNorm() - o.radius * o.radius;
      if (c <= 0.0) return 0.0;
      const double bq = m.dot(d);
      const double disc = bq * bq - c;
      if (bq < 0.0 && disc >= -kContactTolerance * o.radius) {
        best = std::min(best, -bq - std::sqrt(std::max(disc, 0.0)));
      }
      continue;
    }
    if (o.closed && insidePolygon(origin, o.outline)) return 0.0;
    const std::size_t n = o.outline.size();
    const std::size_t edges = o.closed ? n : n - 1;
    for (std::size_t e = 0; e < edges; ++e) {
      best = std::min(best, raySegment(origin, d, o.outline[e], o.outline[(e + 1) % n]));
    }
  }
  return best <= max_range ? best : kInf;
}

void World::addGrid(OccupancyGrid grid) { grids_.push_back(std::move(grid)); }

bool World::collides(const WorldPose& pose, const FootprintSettings& footprint) const {
  if (!pose.allFinite()) throw std::invalid_argument("World::collides: the pose must be finite");
  for (const OccupancyGrid& g : grids_) {
    if (g.collides(pose, footprint)) return true;
  }
  const Box box{footprint.half_length, footprint.half_width};
  std::vector<Point2> body;
  for (const Obstacle& o : obstacles_) {
    if (shapeSignedDistance(o, pose, box, body) <= kContactTolerance) return true;
  }
  return false;
}

double World::clearance(const WorldPose& pose, const FootprintSettings& footprint,
                        int* nearest) const {
  if (!pose.allFinite()) throw std::invalid_argument("World::clearance: the pose must be finite");
  const Box box{footprint.half_length, footprint.half_width};
  double best = kInf;
  int best_index = -1;
  std::vector<Point2> body;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const double d = shapeSignedDistance(obstacles_[i], pose, box, body);
    if (d < best) {
      best = d;
      best_index = static_cast<int>(i);
    }
  }
  for (std::size_t g = 0; g < grids_.size(); ++g) {
    const double d = grids_[g].clearance(pose, footprint);
    if (d < best) {
      best = d;
      best_index = static_cast<int>(obstacles_.size() + g);
    }
  }
  if (nearest != nullptr) *nearest = best_index;
  return best;
}

// ---- world files ----------------------------------------------------------------------------
namespace {

void readObstacle(const YAML::Node& node, std::size_t index, const std::string& source,
                  World& world) {
  std::string where = "obstacles[" + std::to_string(index) + "]";
  if (!node.IsMap()) fail(source, where, "expected a map with a 'type' key");
  if (!node["type"] || !node["type"].IsScalar()) fail(source, where, "missing key 'type'");
  const std::string type = node["type"].Scalar();
  where += " (" + type + ")";
  try {
    if (type == "box") {
      checkKeys(node, {"type", "center", "size", "yaw"}, {"center", "size"}, source, where);
      const Point2 center = readPoint(node["center"], source, where + ".center");
      const Eigen::VectorXd size = readVector(node["size"], 2, source, where + ".size");
      const double yaw = node["yaw"] ? readNumber(node["yaw"], source, where + ".yaw") : 0.0;
      world.addBox(center, size[0], size[1], yaw);
    } else if (type == "circle") {
      checkKeys(node, {"type", "center", "radius"}, {"center", "radius"}, source, where);
      world.addCircle(readPoint(node["center"], source, where + ".center"),
                      readNumber(node["radius"], source, where + ".radius"));
    } else if (type == "polygon") {
      checkKeys(node, {"type", "points"}, {"points"}, source, where);
      const YAML::Node points = node["points"];
      if (!points.IsSequence()) fail(source, where + ".points", "expected a sequence of [x, y]");
      std::vector<Point2> outline;
      for (std::size_t i = 0; i < points.size(); ++i) {
        outline.push_back(
            readPoint(points[i], source, where + ".points[" + std::to_string(i) + "]"));
      }
      world.addPolygon(outline);
    } else if (type == "wall") {
      checkKeys(node, {"type", "from", "to", "thickness"}, {"from", "to"}, source, where);
      const double thickness =
          node["thickness"] ? readNumber(node["thickness"], source, where + ".thickness") : 0.0;
      world.addWall(readPoint(node["from"], source, where + ".from"),
                    readPoint(node["to"], source, where + ".to"), thickness);
    } else {
      fail(source, where, "unknown type (expected box, circle, polygon or wall)");
    }
  } catch (const std::invalid_argument& e) {
    fail(source, where, e.what());
  }
}

}  // namespace

namespace {

std::string joinPath(const std::string& dir, const std::string& path) {
  if (path.empty() || path.front() == '/' || dir.empty()) return path;
  return dir.back() == '/' ? dir + path : dir + "/" + path;
}

std::string directoryOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

}  // namespace

namespace {

// `map: office.yaml` or `map: {file: office.yaml, unknown_is_occupied: true}`.
void readMapEntry(const YAML::Node& node, const std::string& source, const std::string& base_dir,
                  World& world) {
  std::string file;
  bool unknown_is_occupied = true;
  if (node.IsScalar()) {
    file = node.Scalar();
  } else if (node.IsMap()) {
    checkKeys(node, {"file", "unknown_is_occupied"}, {"file"}, source, "map");
    if (!node["file"].IsScalar()) fail(source, "map.file", "expected a path");
    file = node["file"].Scalar();
    if (node["unknown_is_occupied"]) {
      const YAML::Node flag = node["unknown_is_occupied"];
      bool value = false;
      if (!flag.IsScalar() || !YAML::convert<bool>::decode(flag, value)) {
        fail(source, "map.unknown_is_occupied", "expected true or false");
      }
      unknown_is_occupied = value;
    }
  }
  if (file.empty()) {
    fail(source, "map", "expected the path of a map_server map YAML, or {file: ..., "
                        "unknown_is_occupied: ...}");
  }
  world.addGrid(loadOccupancyMap(joinPath(base_dir, file), unknown_is_occupied));
}

}  // namespace

WorldFile parseWorldFile(const std::string& yaml_text, const std::string& source,
                         const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw WorldFileError(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw WorldFileError(source + ": expected a map at the top level");
  checkKeys(root, {"name", "start", "goal", "route", "obstacles", "map"}, {"name", "start"},
            source, "top level");
  WorldFile file;
  if (!root["name"].IsScalar() || root["name"].Scalar().empty()) {
    fail(source, "name", "expected a non-empty string");
  }
  file.name = root["name"].Scalar();
  file.start = readVector(root["start"], 3, source, "start");
  if (root["goal"]) {
    file.goal = readPoint(root["goal"], source, "goal");
    file.has_goal = true;
  }
  if (root["route"]) {
    const YAML::Node route = root["route"];
    if (!route.IsSequence() || route.size() == 0) {
      fail(source, "route", "expected a non-empty sequence of [x, y] points");
    }
    for (std::size_t i = 0; i < route.size(); ++i) {
      file.route.push_back(readPoint(route[i], source, "route[" + std::to_string(i) + "]"));
    }
    if (!file.has_goal) fail(source, "route", "a route needs the goal it ends at");
    if ((file.route.back() - file.goal).norm() > 1e-9) {
      fail(source, "route", "the last point must be the goal");
    }
  }
  if (root["obstacles"]) {
    const YAML::Node obstacles = root["obstacles"];
    if (!obstacles.IsSequence()) fail(source, "obstacles", "expected a sequence");
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      readObstacle(obstacles[i], i, source, file.world);
    }
  }
  if (root["map"]) readMapEntry(root["map"], source, base_dir, file.world);
  return file;
}

double clearanceAhead(const World& world, const FootprintSettings& footprint,
                      const WorldPose& pose, const Eigen::Vector2d& direction, double max_range) {
  constexpr double kSpacing = 0.05;  // [m]
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const auto toWorld = [&](double bx, double by) {
    return Point2(pose.x() + c * bx - s * by, pose.y() + s * bx + c * by);
  };
  const Eigen::Vector2d body_dir(c * direction.x() + s * direction.y(),
                                 -s * direction.x() + c * direction.y());
  const double a = footprint.half_length;
  const double b = footprint.half_width;
  double nearest = std::numeric_limits<double>::infinity();
  // Face f: outward normal n, points p(t) for t in [-1, 1] along it.
  const struct { double nx, ny; } faces[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& f : faces) {
    if (f.nx * body_dir.x() + f.ny * body_dir.y() <= 0.0) continue;
    const double half = f.nx != 0.0 ? b : a;
    const int n = std::max(1, static_cast<int>(std::ceil(2.0 * half / kSpacing)));
    for (int i = 0; i <= n; ++i) {
      const double t = -half + 2.0 * half * i / n;
      const Point2 origin = f.nx != 0.0 ? toWorld(f.nx * a, t) : toWorld(t, f.ny * b);
      nearest = std::min(nearest, world.rayCast(origin, direction, max_range));
    }
  }
  return nearest;
}

WorldFile reversed(const WorldFile& file) {
  if (!file.has_goal) throw std::invalid_argument("world '" + file.name + "' has no goal to start from");
  WorldFile out = file;
  out.name = file.name + "_reversed";
  out.goal = file.start.head<2>();
  out.route.clear();
  if (!file.route.empty()) {
    out.route.assign(file.route.rbegin() + 1, file.route.rend());
    out.route.push_back(out.goal);
  }
  // Start at B facing the first leg back, as a person who has turned around outside.
  const Point2 next = out.route.empty() ? out.goal : out.route.front();
  const Eigen::Vector2d along = next - file.goal;
  const double heading = along.norm() > 0.0 ? std::atan2(along.y(), along.x()) : file.start.z();
  out.start = WorldPose(file.goal.x(), file.goal.y(), heading);
  return out;
}

WorldFile loadWorldFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw WorldFileError(path + ": cannot open the world file");
  std::stringstream text;
  text << in.rdbuf();
  return parseWorldFile(text.str(), path, directoryOf(path));
}

}  // namespace sim
}  // namespace iwander_cbmpc
