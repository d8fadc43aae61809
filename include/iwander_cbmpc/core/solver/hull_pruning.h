// Step 6 of the working-set SLSQP solver (slsqp_ocp_solver.cpp): which points of a (step,
// face) group can bind, so that only those enter SLSQP. Pure plane geometry.
//
// With its face frozen, a CBF row is affine in the obstacle point p: w^T R(theta)(p - q) + c,
// w = gamma n + omega J^T n (n the face's outward normal). Among points that share a face at a
// step, the smallest row is therefore at a vertex of their convex hull, the one extreme in the
// direction -R(theta)^T w, whose angle is theta + angle(n) + atan2(omega, gamma) + pi. Over a
// window of headings around the iterate's only the vertices whose normal cone meets that
// direction's range can bind. This decides what SLSQP sees; the solver's exact check of every
// row after each run is the guarantee.
#pragma once

#include <vector>

#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

/// The convex hull's vertices of pts[idx], counter-clockwise (Andrew's monotone chain;
/// collinear and repeated points dropped), into `hull`. Sorts `idx`. Fewer than 3 points: all
/// of them.
void convexHullVertices(const PointList& pts, std::vector<int>& idx, std::vector<int>& hull);

/// Of a counter-clockwise hull (at least 3 vertices), the vertices extreme in some direction
/// whose angle lies in [from, from + width] [rad], into `kept` (hull order). A vertex's normal
/// cone runs from the outward normal of the edge before it to that of the edge after it.
void keepVerticesExtremeWithin(const PointList& pts, const std::vector<int>& hull, double from,
                               double width, std::vector<int>& kept);

/// The direction range of keepVerticesExtremeWithin() in which a frozen row on the face of
/// outward normal angle `normal_angle` is smallest, for headings theta +- window and yaw rate
/// omega, CBF rate gamma: [theta + normal_angle + atan2(omega, gamma) + pi - window, + 2 window].
double bindingDirectionFrom(double theta, double normal_angle, double omega, double gamma,
                            double window);

}  // namespace iwander_cbmpc
