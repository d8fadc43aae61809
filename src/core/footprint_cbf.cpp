#include "iwander_cbmpc/core/footprint_cbf.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {
namespace {

// J = [[0, 1], [-1, 0]]: J O = (O_y, -O_x).
Eigen::Vector2d applyJ(const Eigen::Vector2d& v) { return Eigen::Vector2d(v.y(), -v.x()); }

}  // namespace

Eigen::Vector2d faceNormal(int face) {
  switch (face) {
    case 0: return Eigen::Vector2d(1.0, 0.0);
    case 1: return Eigen::Vector2d(-1.0, 0.0);
    case 2: return Eigen::Vector2d(0.0, 1.0);
    default: return Eigen::Vector2d(0.0, -1.0);
  }
}

FootprintCbf::FootprintCbf(const FootprintSettings& footprint)
    : half_length_(footprint.half_length),
      half_width_(footprint.half_width),
      offsets_{footprint.half_length, footprint.half_length, footprint.half_width,
               footprint.half_width} {}

Point2 FootprintCbf::bodyFramePoint(const State& x, const Point2& p) {
  const double c = std::cos(x.z());
  const double s = std::sin(x.z());
  const double dx = p.x() - x.x();
  const double dy = p.y() - x.y();
  return Point2(c * dx + s * dy, -s * dx + c * dy);
}

std::array<double, kFaceCount> FootprintCbf::faceValues(const Point2& o) const {
  return {o.x() - offsets_[0], -o.x() - offsets_[1], o.y() - offsets_[2], -o.y() - offsets_[3]};
}

int FootprintCbf::activeFace(const Point2& o) const {
  const auto h = faceValues(o);
  int best = 0;
  for (int j = 1; j < kFaceCount; ++j) {
    if (h[j] > h[best]) best = j;  // strict: ties keep the lowest index
  }
  return best;
}

double FootprintCbf::barrier(const Point2& o) const {
  const auto h = faceValues(o);
  return *std::max_element(h.begin(), h.end());
}

double FootprintCbf::clearance(const Point2& o) const {
  const double ex = std::abs(o.x()) - half_length_;
  const double ey = std::abs(o.y()) - half_width_;
  if (ex <= 0.0 && ey <= 0.0) return std::max(ex, ey);  // inside: minus the penetration depth
  return std::hypot(std::max(ex, 0.0), std::max(ey, 0.0));
}

double FootprintCbf::faceRate(const Point2& o, const Input& u, int face) {
  const Eigen::Vector2d n = faceNormal(face);
  return n.dot(u.z() * applyJ(o) - u.head<2>());
}

Eigen::Vector3d FootprintCbf::faceGradient(const State& x, const Point2& p, int face) {
  const double c = std::cos(x.z());
  const double s = std::sin(x.z());
  const Eigen::Vector2d n = faceNormal(face);
  // dh/dq = -n^T R(theta) = -(R^T n)^T.
  const Eigen::Vector2d rt_n(c * n.x() - s * n.y(), s * n.x() + c * n.y());
  // dh/dtheta = n^T J R (p - q) = n^T J O.
  const Point2 o = bodyFramePoint(x, p);
  return Eigen::Vector3d(-rt_n.x(), -rt_n.y(), n.dot(applyJ(o)));
}

double FootprintCbf::row(const State& x, const Input& u, const Point2& p, int face, double gamma,
                         double h_floor) const {
  const Point2 o = bodyFramePoint(x, p);
  const double h = faceNormal(face).dot(o) - offsets_[face];
  return faceRate(o, u, face) + gamma * (h - h_floor);
}

bool FootprintCbf::besideCorner(const Point2& p, double corner_margin, double min_angle) const {
  // ex and ey are the two separating face values (h_front or h_back, h_left or h_right).
  const double ex = std::abs(p.x()) - half_length_;
  const double ey = std::abs(p.y()) - half_width_;
  return ex > 0.0 && ey > 0.0 && std::hypot(ex, ey) <= corner_margin &&
         std::min(ex, ey) >= std::tan(min_angle) * std::max(ex, ey);
}

double FootprintCbf::barrierFloor(const Point2& p, double safety_margin, bool either_face) const {
  if (either_face) {
    // ex and ey are the two separating face values (h_front or h_back, h_left or h_right).
    const double ex = std::abs(p.x()) - half_length_;
    const double ey = std::abs(p.y()) - half_width_;
    return std::min(std::min(ex, ey), safety_margin);
  }
  return std::min(barrier(p), safety_margin);
}

int FootprintCbf::rowFace(const State& x, const Input& u, const Point2& p, double gamma,
                          double h_floor, RowFace rule, double corner_margin,
                          bool either_face) const {
  const Point2 o = bodyFramePoint(x, p);
  const int largest_value = activeFace(o);
  if (rule == RowFace::kLargestValue) return largest_value;
  const auto h = faceValues(o);
  // p is in the start frame, where x_0 = 0: the face that separates the point at the start.
  const int start_face = activeFace(p);
  // For an outside point at most two faces qualify, the two of the corner it lies beyond.
  int best = -1;
  double best_row = 0.0;
  for (int j = 0; j < kFaceCount; ++j) {
    const bool trusted = j == largest_value || j == start_face || either_face;
    if (!(h[j] >= h_floor + (trusted ? 0.0 : corner_margin))) continue;
    const double r = faceRate(o, u, j) + gamma * (h[j] - h_floor);
    if (best < 0 || r > best_row) {
      best = j;
      best_row = r;
    }
  }
  return best < 0 ? largest_value : best;
}

void FootprintCbf::rowGradient(const State& x, const Input& u, const Point2& p, int face,
                               double gamma, Eigen::Vector3d& d_state,
                               Eigen::Vector3d& d_input) const {
  // r = n^T (omega J + gamma I) O - n^T v - gamma (d + h_floor), O = R(theta)(p - q).
  // dr/dO = n^T (omega J + gamma I) =: w^T; dO/dq = -R; dO/dtheta = J O.
  const double c = std::cos(x.z());
  const double s = std::sin(x.z());
  const Eigen::Vector2d n = faceNormal(face);
  const double omega = u.z();
  // w = (omega J + gamma I)^T n = (omega J^T + gamma I) n, J^T n = (-n_y, n_x).
  const Eigen::Vector2d w(gamma * n.x() - omega * n.y(), gamma * n.y() + omega * n.x());
  const Point2 o = bodyFramePoint(x, p);
  // dr/dq = -w^T R = -(R^T w)^T, R^T = [[c, -s], [s, c]].
  d_state.x() = -(c * w.x() - s * w.y());
  d_state.y() = -(s * w.x() + c * w.y());
  d_state.z() = w.dot(applyJ(o));
  d_input.x() = -n.x();
  d_input.y() = -n.y();
  d_input.z() = n.dot(applyJ(o));
}

bool eitherFaceHolds(const FootprintCbf& cbf, const Point2& p, const OcpSettings& ocp,
                     PointKind kind) {
  if (ocp.row_face != RowFace::kLargestRow) return false;
  switch (kind) {
    case PointKind::kNearEnd:
      return cbf.besideCorner(p, ocp.corner_face_margin, ocp.near_end_beam_angle);
    case PointKind::kSideSurface:
      // Beyond a corner: both faces separate the point.
      return std::abs(p.x()) > cbf.halfLength() && std::abs(p.y()) > cbf.halfWidth();
    case PointKind::kSample:
      break;
  }
  return false;
}

double restFloor(const FootprintCbf& cbf, const Point2& p, const OcpSettings& ocp,
                 PointKind kind) {
  const bool bound_on_surface = kind == PointKind::kNearEnd && eitherFaceHolds(cbf, p, ocp, kind);
  return cbf.barrierFloor(p, ocp.safety_margin, bound_on_surface);
}

}  // namespace iwander_cbmpc
