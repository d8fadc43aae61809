// Hull pruning of the solver (core/solver/hull_pruning.h) on hand-drawn point sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "iwander_cbmpc/core/solver/hull_pruning.h"

using namespace iwander_cbmpc;

namespace {

const double kPi = std::acos(-1.0);

std::vector<int> all(const PointList& pts) {
  std::vector<int> idx(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) idx[i] = static_cast<int>(i);
  return idx;
}

// The unit square's corners 0..3 (counter-clockwise from (0,0)), its centre 4, an edge
// midpoint 5 (collinear) and a repeat of corner 2.
PointList square() {
  return {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {1, 0.5}, {1, 1}};
}

}  // namespace

TEST(HullPruning, SquareHullDropsInteriorCollinearAndRepeatedPoints) {
  const PointList pts = square();
  std::vector<int> idx = all(pts);
  std::vector<int> hull;
  convexHullVertices(pts, idx, hull);
  ASSERT_EQ(hull.size(), 4u);
  // Counter-clockwise from the lowest-leftmost point: (0,0), (1,0), (1,1), (0,1).
  EXPECT_EQ(hull[0], 0);
  EXPECT_EQ(hull[1], 1);
  EXPECT_TRUE(hull[2] == 2 || hull[2] == 6);
  EXPECT_EQ(hull[3], 3);
}

TEST(HullPruning, TwoPointsOrFewerAreTheirOwnHull) {
  const PointList pts = {{0, 0}, {2, 1}};
  std::vector<int> idx = all(pts);
  std::vector<int> hull;
  convexHullVertices(pts, idx, hull);
  EXPECT_EQ(hull.size(), 2u);
  std::vector<int> none;
  convexHullVertices(pts, none, hull);
  EXPECT_TRUE(hull.empty());
}

TEST(HullPruning, VerticesExtremeTowardPlusXAreTheRightCorners) {
  // The square's vertex (1,0) has the normal cone [-pi/2, 0], (1,1) [0, pi/2]: a direction
  // window of +-0.05 rad around 0 meets both and no other.
  const PointList pts = square();
  const std::vector<int> hull = {0, 1, 2, 3};
  std::vector<int> kept;
  keepVerticesExtremeWithin(pts, hull, -0.05, 0.1, kept);
  EXPECT_EQ(kept, (std::vector<int>{1, 2}));
  // Just inside (1,1)'s cone only: (0.1, 0.2).
  keepVerticesExtremeWithin(pts, hull, 0.1, 0.1, kept);
  EXPECT_EQ(kept, (std::vector<int>{2}));
  // Toward -y: (0,0) and (1,0) (window straddling -pi/2, written as 3 pi / 2).
  keepVerticesExtremeWithin(pts, hull, 1.5 * kPi - 0.05, 0.1, kept);
  EXPECT_EQ(kept, (std::vector<int>{0, 1}));
  // A window around the whole circle keeps every vertex.
  keepVerticesExtremeWithin(pts, hull, 0.0, 2.0 * kPi, kept);
  EXPECT_EQ(kept.size(), 4u);
}

TEST(HullPruning, KeptVertexIsTheMinimiserOfTheRowItStandsFor) {
  // A frozen row w^T p + c is smallest at the vertex extreme in -w. For 200 directions the
  // brute-force minimiser over all points is among the vertices kept for a window around it.
  const PointList pts = {{0.3, 0.1}, {1.2, -0.4}, {2.0, 0.5}, {1.1, 1.4}, {-0.2, 0.9},
                         {0.9, 0.4}, {1.0, 0.6}};
  std::vector<int> idx = all(pts);
  std::vector<int> hull;
  convexHullVertices(pts, idx, hull);
  std::vector<int> kept;
  for (int s = 0; s < 200; ++s) {
    const double angle = 2.0 * kPi * s / 200.0;
    const Point2 w(-std::cos(angle), -std::sin(angle));  // the direction -w has this angle
    int best = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (w.dot(pts[i]) < w.dot(pts[static_cast<std::size_t>(best)])) best = static_cast<int>(i);
    }
    keepVerticesExtremeWithin(pts, hull, angle - 0.01, 0.02, kept);
    EXPECT_NE(std::find(kept.begin(), kept.end(), best), kept.end()) << "direction " << angle;
  }
}

TEST(HullPruning, BindingDirectionOfTheFrontFaceAtRest) {
  // Front face (normal angle 0), heading 0, no yaw rate: the row is smallest at the point
  // extreme toward -x (angle pi), the point nearest the front face.
  EXPECT_NEAR(bindingDirectionFrom(0.0, 0.0, 0.0, 1.0, 0.05), kPi - 0.05, 1e-15);
  // Turning at omega = gamma tilts it by atan(1) = pi/4.
  EXPECT_NEAR(bindingDirectionFrom(0.2, 0.0, 1.0, 1.0, 0.0), 0.2 + kPi + kPi / 4.0, 1e-15);
}
