#include "iwander_cbmpc/core/solver/hull_pruning.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

// Whether the arcs [a0, a0 + wa] and [b0, b0 + wb] of the circle meet.
bool arcsOverlap(double a0, double wa, double b0, double wb) {
  return wrap(b0 - a0) <= wa || wrap(a0 - b0) <= wb;
}

}  // namespace

void convexHullVertices(const PointList& pts, std::vector<int>& idx, std::vector<int>& hull) {
  hull.clear();
  if (idx.size() <= 2) {
    hull = idx;
    return;
  }
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return pts[a].x() < pts[b].x() || (pts[a].x() == pts[b].x() && pts[a].y() < pts[b].y());
  });
  auto cross = [&](int o, int a, int b) {
    return (pts[a].x() - pts[o].x()) * (pts[b].y() - pts[o].y()) -
           (pts[a].y() - pts[o].y()) * (pts[b].x() - pts[o].x());
  };
  std::vector<int>& h = hull;
  h.resize(2 * idx.size());
  std::size_t n = 0;
  for (int i : idx) {
    while (n >= 2 && cross(h[n - 2], h[n - 1], i) <= 0.0) --n;
    h[n++] = i;
  }
  for (std::size_t t = idx.size() - 1, lower = n + 1; t-- > 0;) {
    const int i = idx[t];
    while (n >= lower && cross(h[n - 2], h[n - 1], i) <= 0.0) --n;
    h[n++] = i;
  }
  h.resize(n > 1 ? n - 1 : n);  // the last point repeats the first
}

void keepVerticesExtremeWithin(const PointList& pts, const std::vector<int>& hull, double from,
                               double width, std::vector<int>& kept) {
  const std::size_t m = hull.size();
  // Outward normal angle of the counter-clockwise edge from hull[i] to hull[i + 1].
  const auto edgeNormal = [&](std::size_t i) {
    const Point2 d = pts[hull[(i + 1) % m]] - pts[hull[i]];
    return std::atan2(-d.x(), d.y());
  };
  kept.clear();
  for (std::size_t i = 0; i < m; ++i) {
    const double cone_from = edgeNormal((i + m - 1) % m);
    const double cone = wrap(edgeNormal(i) - cone_from);
    if (arcsOverlap(from, width, cone_from, cone)) kept.push_back(hull[i]);
  }
}

double bindingDirectionFrom(double theta, double normal_angle, double omega, double gamma,
                            double window) {
  return theta + normal_angle + kPi + std::atan2(omega, gamma) - window;
}

}  // namespace iwander_cbmpc
