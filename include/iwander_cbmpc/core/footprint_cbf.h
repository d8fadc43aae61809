// Control barrier functions on the four faces of the rectangular footprint, paper Sec. III-D,
// with the corrections of paper/NOTES.md.
//
//   O = R(theta) (p - q),  R(theta) = [[c, s], [-s, c]]      point p seen from pose (q, theta)
//   h_j = n_j^T O - d_j,  N = [[1,0],[-1,0],[0,1],[0,-1]],  d = [a, a, b, b]      Eq. (10)
//
// Differences from the paper:
//  - a point is outside the footprint when AT LEAST ONE h_j > 0 (the paper's |O_x| > a AND
//    |O_y| > b would forbid the regions beside the faces). The barrier of a point is
//    h = max_j h_j and its active face is the separating one, j* = argmax_j h_j (ties: lowest j).
//  - dh_j/dtheta = +n_j^T R'(theta) (p - q), R' = J R, J = [[0, 1], [-1, 0]]; the paper's Eq. (11)
//    prints a minus sign in front of this term.
//
// Along the dynamics xdot = g(x, u) of Eq. (2) the rate of a face function is
//   dh_j/dt = n_j^T (omega J O - v),   v = (vx, vy)
// (the velocity of a static point seen from the moving body frame), and the CBF row of Eq. (12b)
// for one point at one horizon step is
//   r = dh_j/dt + gamma (h_j - h_floor) + s_k >= 0.
// h_floor is 0 for a point that starts outside the footprint. For a point already inside at the
// start of the horizon (h_0 < 0) the controller uses h_floor = h_0: the point may never be driven
// deeper, and every motion that moves it outward stays admissible (escape, not a freeze).
//
// Which face a row imposes (RowFace). Beyond a corner of the footprint two faces separate a
// point (h_j > 0 for both). The paper's row takes the larger one, j*. That is a valid barrier but
// a conservative one: a motion that shrinks the larger face while it grows the other one, such
// as sliding past a wall with the corner against it while turning back into line, is held to
// gamma h_j*, although the point is moving away. Any face with h_j >= h_floor is a barrier in its
// own right: while its row holds, h_j >= h_floor stays true, so the point stays outside (and
// at its floor). kLargestRow therefore imposes, among the faces that separate the point by at
// least h_floor, the one whose row is largest: the point is kept if ANY separating face's row
// holds. Where one face separates the point (beside a face) or none does (inside), it is j*.
// Beyond the corner the smaller face is trusted only with a margin over the floor
// (OcpSettings::corner_face_margin: the points are a thinned sample of surfaces), except the
// face that separates the point at the start of the horizon (x_0 = 0): it held the point there,
// and a point 1 mm in front of a front corner must not lose its front face to a side face that
// a millimetre of sideways motion makes the larger one (the plan could then not come back).
// Nor does a too-close near end that starts beyond a corner, within corner_face_margin of it,
// on a beam at least OcpSettings::near_end_beam_angle from both faces' lines (a LiDAR on the
// corner read "too close": something lies within range_min along that beam, and the fusion
// places it 1 mm from the sensor, perception/scan_fusion.h). It is a bound on a surface, not a
// sample of one: both faces of the corner hold it, each to the point's floor, which for such a
// point is the smaller of its two face values (barrierFloor()). Held by the larger face, the
// one that forbids moving on, the near ends of a wall 4 cm beside a corner froze the walker in
// a corridor gap 16 cm wider than itself. Why the angle: an obstacle that enters range_min on a
// beam at angle a from the line of the face the walker slides along lies range_min sin(a)
// beside that line (1.55 cm for 6 cm and 15 deg); a beam closer to the line keeps the larger
// face and stops the slide. Without the angle the walker slid past clutter with 0.2 mm to
// spare (campaign). Measured points keep the margin rule and the floor min(h_0, safety_margin),
// except a side-surface sample (perception/scan_fusion.h: the unthinned surface within a voxel
// of it runs no nearer to the corner's side face than it does), which either face of its
// corner may hold from that floor: the margin is for a surface reaching from the sample across
// the larger face, which the fusion has ruled out there.
#pragma once

#include <array>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

constexpr int kFaceCount = 4;
enum class Face : int { kFront = 0, kBack = 1, kLeft = 2, kRight = 3 };

/// n_j, the outward normal of face j in the body frame.
Eigen::Vector2d faceNormal(int face);

class FootprintCbf {
 public:
  explicit FootprintCbf(const FootprintSettings& footprint);

  double halfLength() const { return half_length_; }
  double halfWidth() const { return half_width_; }

  /// d_j of face j [m].
  double faceOffset(int face) const { return offsets_[face]; }

  /// O = R(theta) (p - q): the start-frame point p in the body frame of pose x.
  static Point2 bodyFramePoint(const State& x, const Point2& p);

  /// h_j = n_j^T O - d_j for the four faces, O in the body frame.
  std::array<double, kFaceCount> faceValues(const Point2& body_point) const;

  /// j* = argmax_j h_j, ties to the lowest index.
  int activeFace(const Point2& body_point) const;

  /// h = max_j h_j: > 0 outside, 0 on the boundary, < 0 inside [m].
  double barrier(const Point2& body_point) const;

  /// Euclidean distance from the footprint rectangle to the point; minus the penetration
  /// depth (= barrier) for a point inside [m].
  double clearance(const Point2& body_point) const;

  /// dh_j/dt = n_j^T (omega J O - v) for the body input u.
  static double faceRate(const Point2& body_point, const Input& u, int face);

  /// Gradient of h_j with respect to the state: [dh/dq_x, dh/dq_y, dh/dtheta].
  static Eigen::Vector3d faceGradient(const State& x, const Point2& p, int face);

  /// The CBF row r(x, u) = dh_j/dt + gamma (h_j - h_floor) for start-frame point p (no slack).
  double row(const State& x, const Input& u, const Point2& p, int face, double gamma,
             double h_floor) const;

  /// True when the start-frame point p lies beyond a corner (two faces separate it), within
  /// corner_margin of the footprint (Euclidean distance), and its direction from the corner
  /// makes at least min_angle [rad] with both faces' lines (smaller face value >= tan(min_angle)
  /// times the larger one).
  bool besideCorner(const Point2& p, double corner_margin, double min_angle) const;

  /// h_floor of the start-frame point p outside or inside the footprint, the level below which
  /// the point may not come (the rest point of step(), settings.h): min(h_0, safety_margin),
  /// h_0 = barrier(p); with either_face (a point that either face of its corner may hold),
  /// min(smaller face value, safety_margin), so that both faces separate it by its floor at the
  /// start.
  double barrierFloor(const Point2& p, double safety_margin, bool either_face) const;

  /// The face whose row is imposed for start-frame point p at pose x and input u.
  /// With kLargestRow j* and the face separating p at x_0 = 0 qualify if they separate the point
  /// by at least h_floor, any other face by h_floor + corner_margin; with either_face every
  /// face that separates it by h_floor qualifies.
  int rowFace(const State& x, const Input& u, const Point2& p, double gamma, double h_floor,
              RowFace rule, double corner_margin = 0.0, bool either_face = false) const;

  /// Partial derivatives of row() with respect to x (3) and u (3).
  void rowGradient(const State& x, const Input& u, const Point2& p, int face, double gamma,
                   Eigen::Vector3d& d_state, Eigen::Vector3d& d_input) const;

 private:
  double half_length_;
  double half_width_;
  std::array<double, kFaceCount> offsets_;
};

/// Whether step() lets either face of its corner hold the start-frame point p (ocp.row_face
/// kLargestRow only): a too-close near end besideCorner(p, ocp.corner_face_margin,
/// ocp.near_end_beam_angle), or a side-surface sample anywhere beyond a corner (then without
/// corner_face_margin over the floor: the surface it samples does not reach across the larger
/// face, the reason for that margin).
bool eitherFaceHolds(const FootprintCbf& cbf, const Point2& p, const OcpSettings& ocp,
                     PointKind kind);

/// The floor step() gives the start-frame point p: cbf.barrierFloor(p) with ocp.safety_margin,
/// either_face for a near end that eitherFaceHolds() (a side-surface sample keeps the floor of
/// a measured point). One rule for the controller, the supervisor's exact check, its
/// obstacle-aware brake and its stopping guard (the last two see measured points only).
double restFloor(const FootprintCbf& cbf, const Point2& p, const OcpSettings& ocp,
                 PointKind kind = PointKind::kSample);

}  // namespace iwander_cbmpc
