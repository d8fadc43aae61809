// Footprint-frame geometry shared by the simulator's obstacle layers (shapes and occupancy
// grids): the walker's rectangle [-a, a] x [-b, b] against points, segments and outlines, with
// World's contact convention (touching within kContactTolerance counts). Internal to the sim
// library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {
namespace geometry {

constexpr double kInf = std::numeric_limits<double>::infinity();

inline double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

inline bool allFinite(const Point2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

inline double pointSegmentDistance(const Point2& p, const Point2& s0, const Point2& s1) {
  const Eigen::Vector2d e = s1 - s0;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - s0).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (p - (s0 + t * e)).norm();
}

// Ray o + t d (d unit) against the closed segment [s0, s1]: smallest t >= 0, or +inf.
inline double raySegment(const Point2& o, const Eigen::Vector2d& d, const Point2& s0, const Point2& s1) {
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
inline bool insidePolygon(const Point2& p, const std::vector<Point2>& poly) {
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

inline double distanceToOutline(const Point2& p, const std::vector<Point2>& poly) {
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

// Signed distance of a circle (centre in body coordinates) to the footprint box.
inline double circleSignedDistance(const Point2& center, double radius, const Box& box) {
  const double d = box.pointDistance(center);
  if (d > 0.0) return d - radius;
  return -(radius + box.depth(center));
}

// Signed distance of an outline (body coordinates; closed: a solid polygon, open: a polyline)
// to the footprint box: the distance when apart, minus the deepest penetration of a boundary
// point of one into the other when they overlap (0 when they touch).
inline double outlineSignedDistance(const std::vector<Point2>& outline, bool closed,
                                    const Box& box) {
  const std::size_t n = outline.size();
  const std::size_t edges = closed ? n : n - 1;
  double distance = kInf;
  for (std::size_t e = 0; e < edges; ++e) {
    distance = std::min(distance, box.segmentDistance(outline[e], outline[(e + 1) % n]));
  }
  bool corner_inside = false;
  if (closed) {
    for (const Point2& c : box.corners()) {
      corner_inside = corner_inside || insidePolygon(c, outline);
    }
  }
  if (distance > kContactTolerance && !corner_inside) return distance;
  double depth = 0.0;
  for (std::size_t e = 0; e < edges; ++e) {
    depth = std::max(depth, box.segmentDepth(outline[e], outline[(e + 1) % n]));
  }
  if (closed) {
    for (const Point2& c : box.corners()) {
      if (insidePolygon(c, outline)) depth = std::max(depth, distanceToOutline(c, outline));
    }
  }
  return -depth;
}

}  // namespace geometry
}  // namespace sim
}  // namespace iwander_cbmpc
