#include "iwander_cbmpc/sim/world.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "iwander_cbmpc/core/footprint_cbf.h"

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

bool allFinite(const Point2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

double pointSegmentDistance(const Point2& p, const Point2& s0, const Point2& s1) {
  const Eigen::Vector2d e = s1 - s0;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - s0).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (p - (s0 + t * e)).norm();
}

// Ray o + t d (d unit) against the closed segment [s0, s1]: smallest t >= 0, or +inf.
double raySegment(const Point2& o, const Eigen::Vector2d& d, const Point2& s0, const Point2& s1) {
  const Eigen::Vector2d e = s1 - s0;
  const Eigen::Vector2d w = s0 - o;
  const double denom = cross(d, e);
  const double scale = std::max(1.0, e.norm());
  if (std::abs(denom) > 1e-12 * scale) {
    const double t = cross(w, e) / denom;
    const double s = cross(w, d) / denom;
    const double s_tol = kContactTolerance / std::max(e.norm(), 1e-300);
    if (t >= -kContactTolerance && s >= -s_tol && s <= 1.0 + s_tol) return std::max(t, 0.0);
    return kInf;
  }
  // Parallel: a hit only when collinear (the ray runs along the edge).
  if (std::abs(cross(w, d)) > kContactTolerance) return kInf;
  const double t0 = w.dot(d);
  const double t1 = (s1 - o).dot(d);
  if (std::max(t0, t1) < -kContactTolerance) return kInf;
  return std::max(0.0, std::min(t0, t1));
}

// Crossing-number test with the boundary counted as inside.
bool insidePolygon(const Point2& p, const std::vector<Point2>& poly) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = poly[i];
    const Point2& b = poly[j];
    if (pointSegmentDistance(p, a, b) <= kContactTolerance) return true;
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double distanceToOutline(const Point2& p, const std::vector<Point2>& poly) {
  double d = kInf;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    d = std::min(d, pointSegmentDistance(p, poly[j], poly[i]));
  }
  return d;
}

// The footprint in its own frame is the box [-a, a] x [-b, b]; obstacles are brought into it.
struct Box {
  double a;
  double b;

  double pointDistance(const Point2& p) const {
    const double dx = std::max(std::abs(p.x()) - a, 0.0);
    const double dy = std::max(std::abs(p.y()) - b, 0.0);
    return std::hypot(dx, dy);
  }
  // Distance from p to the box boundary when p is inside (the barrier of footprint_cbf.h).
  double depth(const Point2& p) const { return std::min(a - std::abs(p.x()), b - std::abs(p.y())); }

  std::array<Point2, 4> corners() const {
    return {Point2(a, b), Point2(-a, b), Point2(-a, -b), Point2(a, -b)};
  }

  // Liang-Barsky clip of the closed segment against the closed box (grown by the tolerance).
  bool segmentIntersects(const Point2& p0, const Point2& p1) const {
    const Eigen::Vector2d d = p1 - p0;
    const double ea = a + kContactTolerance;
    const double eb = b + kContactTolerance;
    const std::array<double, 4> p{-d.x(), d.x(), -d.y(), d.y()};
    const std::array<double, 4> q{p0.x() + ea, ea - p0.x(), p0.y() + eb, eb - p0.y()};
    double t0 = 0.0;
    double t1 = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (p[i] == 0.0) {
        if (q[i] < 0.0) return false;
      } else {
        const double r = q[i] / p[i];
        if (p[i] < 0.0) t0 = std::max(t0, r);
        else t1 = std::min(t1, r);
        if (t0 > t1) return false;
      }
    }
    return true;
  }

  double segmentDistance(const Point2& p0, const Point2& p1) const {
    if (segmentIntersects(p0, p1)) return 0.0;
    // Two disjoint convex shapes in the plane are closest at a vertex of one of them.
    double d = std::min(pointDistance(p0), pointDistance(p1));
    for (const Point2& c : corners()) d = std::min(d, pointSegmentDistance(c, p0, p1));
    return d;
  }

  // max over the segment of depth(): the max of a minimum of four linear functions of the
  // segment parameter, attained at an end or where two of them cross.
  double segmentDepth(const Point2& p0, const Point2& p1) const {
    const Eigen::Vector2d d = p1 - p0;
    // depth(p0 + t d) = min_k (c_k + m_k t) inside.
    const std::array<double, 4> c{a - p0.x(), a + p0.x(), b - p0.y(), b + p0.y()};
    const std::array<double, 4> m{-d.x(), d.x(), -d.y(), d.y()};
    auto value = [&](double t) {
      double v = kInf;
      for (int k = 0; k < 4; ++k) v = std::min(v, c[k] + m[k] * t);
      return v;
    };
    double best = std::max(value(0.0), value(1.0));
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        if (m[i] == m[j]) continue;
        const double t = (c[j] - c[i]) / (m[i] - m[j]);
        if (t > 0.0 && t < 1.0) best = std::max(best, value(t));
      }
    }
    return std::max(best, 0.0);
  }
};

// Signed distance of one obstacle (in body coordinates) to the footprint box.
double signedDistance(const Obstacle& obstacle, const std::vector<Point2>& outline,
                      const Point2& center, const Box& box) {
  if (obstacle.type == ObstacleType::kCircle) {
    const double d = box.pointDistance(center);
    if (d > 0.0) return d - obstacle.radius;
    return -(obstacle.radius + box.depth(center));
  }
  const std::size_t n = outline.size();
  const std::size_t edges = obstacle.closed ? n : n - 1;
  double distance = kInf;
  for (std::size_t e = 0; e < edges; ++e) {
    distance = std::min(distance, box.segmentDistance(outline[e], outline[(e + 1) % n]));
  }
  bool corner_inside = false;
  if (obstacle.closed) {
    for (const Point2& c : box.corners()) {
      corner_inside = corner_inside || insidePolygon(c, outline);
    }
  }
  if (distance > kContactTolerance && !corner_inside) return distance;
  double depth = 0.0;
  for (std::size_t e = 0; e < edges; ++e) {
    depth = std::max(depth, box.segmentDepth(outline[e], outline[(e + 1) % n]));
  }
  if (obstacle.closed) {
    for (const Point2& c : box.corners()) {
      if (insidePolygon(c, outline)) depth = std::max(depth, distanceToOutline(c, outline));
    }
  }
  return -depth;
}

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

bool World::collides(const WorldPose& pose, const FootprintSettings& footprint) const {
  return clearance(pose, footprint) <= kContactTolerance;
}

double World::clearance(const WorldPose& pose, const FootprintSettings& footprint,
                        int* nearest) const {
  const Box box{footprint.half_length, footprint.half_width};
  double best = kInf;
  int best_index = -1;
  std::vector<Point2> body;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const Obstacle& o = obstacles_[i];
    body.clear();
    for (const Point2& p : o.outline) body.push_back(FootprintCbf::bodyFramePoint(pose, p));
    const Point2 center = FootprintCbf::bodyFramePoint(pose, o.center);
    const double d = signedDistance(o, body, center, box);
    if (d < best) {
      best = d;
      best_index = static_cast<int>(i);
    }
  }
  if (nearest != nullptr) *nearest = best_index;
  return best;
}

// ---- world files ----------------------------------------------------------------------------
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& where,
                       const std::string& what) {
  throw WorldFileError(source + ": " + where + ": " + what);
}

double readNumber(const YAML::Node& node, const std::string& source, const std::string& where) {
  if (!node.IsScalar()) fail(source, where, "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, where, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(source, where, "must be finite");
  return v;
}

Eigen::VectorXd readVector(const YAML::Node& node, std::size_t size, const std::string& source,
                           const std::string& where) {
  if (!node.IsSequence() || node.size() != size) {
    fail(source, where, "expected a sequence of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    v[static_cast<Eigen::Index>(i)] = readNumber(node[i], source, where);
  }
  return v;
}

Point2 readPoint(const YAML::Node& node, const std::string& source, const std::string& where) {
  return readVector(node, 2, source, where);
}

// Every key of `map` must be in `allowed`, every key of `required` present.
void checkKeys(const YAML::Node& map, const std::set<std::string>& allowed,
               const std::set<std::string>& required, const std::string& source,
               const std::string& where) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (allowed.count(key) == 0) fail(source, where, "unknown key '" + key + "'");
  }
  for (const std::string& key : required) {
    if (!map[key]) fail(source, where, "missing key '" + key + "'");
  }
}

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

// A PGM image (P5 binary with maxval <= 255, or P2 ASCII with maxval <= 65535), as values
// scaled to 0..255. Row 0 is the top row.
struct Pgm {
  int width = 0;
  int height = 0;
  std::vector<double> value;  // width * height, row-major
};

Pgm readPgm(const std::string& path) {
  constexpr long kMaxCells = 4096L * 4096L;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldFileError(path + ": cannot open the map image");
  const auto bad = [&path](const std::string& what) {
    return WorldFileError(path + ": not a usable PGM image: " + what);
  };
  // Header tokens, skipping whitespace and '#' comments.
  const auto token = [&]() {
    std::string t;
    char c = 0;
    while (in.get(c)) {
      if (c == '#') {
        std::string comment;
        std::getline(in, comment);
      } else if (!std::isspace(static_cast<unsigned char>(c))) {
        t.push_back(c);
        break;
      }
    }
    while (in.get(c) && !std::isspace(static_cast<unsigned char>(c))) t.push_back(c);
    return t;
  };
  const auto number = [&](const char* what, long max) {
    const std::string t = token();
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      throw bad(std::string("bad ") + what + " '" + t + "'");
    }
    const long v = std::stol(t);
    if (v < 1 || v > max) throw bad(std::string(what) + " " + t + " out of range");
    return v;
  };
  const std::string magic = token();
  if (magic != "P5" && magic != "P2") throw bad("magic '" + magic + "', expected P5 or P2");
  Pgm pgm;
  pgm.width = static_cast<int>(number("width", 4096));
  pgm.height = static_cast<int>(number("height", 4096));
  const long maxval = number("maxval", magic == "P5" ? 255 : 65535);
  const long cells = static_cast<long>(pgm.width) * pgm.height;
  if (cells > kMaxCells) throw bad("more than 4096 x 4096 cells");
  pgm.value.resize(static_cast<std::size_t>(cells));
  const double scale = 255.0 / static_cast<double>(maxval);
  if (magic == "P5") {
    // The single whitespace after maxval was consumed by token().
    std::vector<unsigned char> bytes(static_cast<std::size_t>(cells));
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(cells));
    if (in.gcount() != cells) throw bad("the pixel data ends early");
    for (long i = 0; i < cells; ++i) {
      if (bytes[static_cast<std::size_t>(i)] > maxval) throw bad("a pixel exceeds maxval");
      pgm.value[static_cast<std::size_t>(i)] = bytes[static_cast<std::size_t>(i)] * scale;
    }
  } else {
    for (long i = 0; i < cells; ++i) {
      const std::string t = token();
      if (t.empty()) throw bad("the pixel data ends early");
      if (t.size() > 5 || t.find_first_not_of("0123456789") != std::string::npos) {
        throw bad("bad pixel '" + t + "'");
      }
      const long v = std::stol(t);
      if (v > maxval) throw bad("a pixel exceeds maxval");
      pgm.value[static_cast<std::size_t>(i)] = static_cast<double>(v) * scale;
    }
  }
  return pgm;
}

}  // namespace

int addOccupancyMap(const std::string& map_yaml_path, World& world) {
  std::ifstream in(map_yaml_path);
  if (!in) throw WorldFileError(map_yaml_path + ": cannot open the map file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw WorldFileError(map_yaml_path + ": not valid YAML: " + e.what());
  }
  const std::string& source = map_yaml_path;
  if (!root.IsMap()) throw WorldFileError(source + ": expected a map at the top level");
  checkKeys(root, {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh",
                   "mode"},
            {"image", "resolution", "origin", "occupied_thresh"}, source, "map");
  if (!root["image"].IsScalar() || root["image"].Scalar().empty()) {
    fail(source, "image", "expected a file name");
  }
  const double resolution = readNumber(root["resolution"], source, "resolution");
  if (!(resolution > 0.0)) fail(source, "resolution", "must be > 0 [m]");
  const Eigen::VectorXd origin = readVector(root["origin"], 3, source, "origin");
  const double occupied = readNumber(root["occupied_thresh"], source, "occupied_thresh");
  if (!(occupied >= 0.0 && occupied <= 1.0)) fail(source, "occupied_thresh", "must be in [0, 1]");
  bool negate = false;
  if (root["negate"]) {
    const double n = readNumber(root["negate"], source, "negate");
    if (n != 0.0 && n != 1.0) fail(source, "negate", "must be 0 or 1");
    negate = n == 1.0;
  }
  if (root["mode"] && (!root["mode"].IsScalar() || root["mode"].Scalar() != "trinary")) {
    fail(source, "mode", "only 'trinary' (the default) is supported");
  }
  const Pgm pgm = readPgm(joinPath(directoryOf(map_yaml_path), root["image"].Scalar()));

  const double c = std::cos(origin[2]);
  const double s = std::sin(origin[2]);
  int boxes = 0;
  for (int row = 0; row < pgm.height; ++row) {
    // The map's y grows upward; the image's rows grow downward.
    const double y = (pgm.height - 1 - row + 0.5) * resolution;
    int col = 0;
    while (col < pgm.width) {
      const auto isOccupied = [&](int x) {
        const double v = pgm.value[static_cast<std::size_t>(row) * pgm.width + x];
        const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
        return p > occupied;
      };
      if (!isOccupied(col)) {
        ++col;
        continue;
      }
      const int first = col;
      while (col < pgm.width && isOccupied(col)) ++col;
      const double x = 0.5 * (first + col) * resolution;  // centre of the run, map frame
      const Point2 centre(origin[0] + c * x - s * y, origin[1] + s * x + c * y);
      world.addBox(centre, (col - first) * resolution, resolution, origin[2]);
      ++boxes;
    }
  }
  return boxes;
}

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
  if (root["map"]) {
    if (!root["map"].IsScalar() || root["map"].Scalar().empty()) {
      fail(source, "map", "expected the path of a map_server map YAML");
    }
    addOccupancyMap(joinPath(base_dir, root["map"].Scalar()), file.world);
  }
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
