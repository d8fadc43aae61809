#include "iwander_cbmpc/supervisor/stopping_guard.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace iwander_cbmpc {
namespace supervisor {

namespace {

// Longest stop rolled out [s]: 1 m/s at the smallest deceleration the envelope allows stands
// well within it.
constexpr double kMaxStopS = 10.0;
// Substeps per period. Within one the base's velocity is linear in time (it ramps at its
// limits), so the midpoint velocity gives the exact translation.
constexpr int kSubsteps = 4;
// Rounding only: a point the walker slides along keeps its h to the last bit or so [m].
constexpr double kRounding = 1e-9;

// A lower bound of the barrier along one substep, exact at its ends: min over t in [0, 1] of
//   max_j (a_j + (b_j - a_j) t) - 4 bow t (1 - t).
// The face values are linear along the chord from a (start) to b (end); the point's true path
// is an arc off the chord by at most 4 bow t (1 - t) at chord fraction t (bow: its largest
// offset, at the middle), which is zero at both ends, where the pose is exact. A max of lines
// minus a convex parabola is convex; its minimum lies at an end, where two lines cross, or
// where one line's own parabola is lowest.
double minAlongSubstep(const std::array<double, kFaceCount>& a,
                       const std::array<double, kFaceCount>& b, double bow) {
  const double curvature = 4.0 * bow;
  const auto at = [&](double t) {
    double h = -HUGE_VAL;
    for (int j = 0; j < kFaceCount; ++j) h = std::max(h, a[j] + (b[j] - a[j]) * t);
    return h - curvature * t * (1.0 - t);
  };
  double best = std::min(at(0.0), at(1.0));
  for (int j = 0; j < kFaceCount; ++j) {
    for (int k = j + 1; k < kFaceCount; ++k) {
      const double slope = (b[j] - a[j]) - (b[k] - a[k]);
      if (slope == 0.0) continue;
      const double t = (a[k] - a[j]) / slope;
      if (t > 0.0 && t < 1.0) best = std::min(best, at(t));
    }
    if (curvature > 0.0) {
      // d/dt (a_j + g t - c t (1 - t)) = g - c (1 - 2 t) = 0.
      const double t = 0.5 * (1.0 - (b[j] - a[j]) / curvature);
      if (t > 0.0 && t < 1.0) best = std::min(best, at(t));
    }
  }
  return best;
}

}  // namespace

StoppingGuard::StoppingGuard(const CbmpcSettings& settings)
    : settings_(settings),
      cbf_(settings.footprint),
      corner_radius_(std::hypot(settings.footprint.half_length, settings.footprint.half_width)) {}

double StoppingGuard::reach(const Input& from, const Input& command) const {
  // How far any point of the footprint can travel along the rollout: at most the faster of the
  // two speeds, (planar speed + corner radius x yaw rate), for T plus the longest channel's stop.
  const Eigen::Vector3d& decel = settings_.braking.deceleration;
  double stop_s = 0.0;
  double speed = 0.0;
  for (const Input& u : {from, command}) {
    for (int d = 0; d < 3; ++d) stop_s = std::max(stop_s, std::abs(u[d]) / decel[d]);
    speed = std::max(speed, std::hypot(u.x(), u.y()) + corner_radius_ * std::abs(u.z()));
  }
  return speed * (settings_.ocp.step_s + stop_s);
}

namespace {

// Mean over [t0, t1] of min(reach, rate t), rate > 0: a channel's change while it ramps at its
// limit toward a change of `reach` (>= 0).
double meanRamp(double reach, double rate, double t0, double t1) {
  const double knee = reach / rate;
  double area;
  if (t1 <= knee) {
    area = 0.5 * rate * (t1 * t1 - t0 * t0);
  } else if (t0 >= knee) {
    area = reach * (t1 - t0);
  } else {
    area = 0.5 * rate * (knee * knee - t0 * t0) + reach * (t1 - knee);
  }
  return area / (t1 - t0);
}

}  // namespace

void StoppingGuard::buildProfile(const Input& from, const Input& command) {
  // Mean velocity per substep (exact translation for a velocity linear in time): the first
  // period ramps each channel from `from` toward `command` at its limit, then each channel
  // falls to rest at its limit.
  const double t = settings_.ocp.step_s;
  const double dt = t / kSubsteps;
  const Eigen::Vector3d& a = settings_.braking.deceleration;
  profile_.clear();
  Input end_of_period;
  for (int d = 0; d < 3; ++d) {
    end_of_period[d] = from[d] + std::clamp(command[d] - from[d], -a[d] * t, a[d] * t);
  }
  for (int j = 0; j < kSubsteps; ++j) {
    Input v;
    for (int d = 0; d < 3; ++d) {
      const double change = command[d] - from[d];
      v[d] = from[d] + std::copysign(meanRamp(std::abs(change), a[d], j * dt, (j + 1) * dt), change);
    }
    profile_.push_back(v);
  }
  for (int j = 0; j * dt < kMaxStopS; ++j) {
    Input v;
    bool moving = false;
    for (int d = 0; d < 3; ++d) {
      const double speed = std::abs(end_of_period[d]);
      const double lost = meanRamp(speed, a[d], j * dt, (j + 1) * dt);
      v[d] = std::copysign(speed - lost, end_of_period[d]);
      moving = moving || speed - lost > 0.0;
    }
    if (!moving) break;
    profile_.push_back(v);
  }
}

bool StoppingGuard::stoppable(const Input& from, const Input& command) {
  const double r = reach(from, command);
  near_.clear();
  near_floors_.clear();
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    if (candidate_h_[i] - r <= candidate_floors_[i]) {
      near_.push_back(candidates_[i]);
      near_floors_.push_back(candidate_floors_[i]);
    }
  }
  if (near_.empty()) return true;
  buildProfile(from, command);
  const double dt = settings_.ocp.step_s / kSubsteps;
  // The body-frame path of a world point over a substep is straight only without rotation;
  // with it the path is an arc about the instantaneous centre of rotation, |v| / |w| from the
  // body's centre, of radius R <= rho + |v| / |w| (rho: the point's distance from the body's
  // centre, at most the corner radius plus the reach), turning by phi = |w| dt. The arc stands
  // off its chord by at most R (1 - cos(phi / 2)) <= R phi^2 / 8 = (rho w^2 + |v| |w|) dt^2 / 8
  // at the middle, and at chord fraction t by at most 4 t (1 - t) times that over
  // cos(phi / 2) (minAlongSubstep).
  const double rho = corner_radius_ + r;
  // How far a point can still move relative to the body from each substep on (suffix sums):
  // a point whose barrier stands higher above its floor than that is done.
  travel_left_.assign(profile_.size() + 1, 0.0);
  for (std::size_t k = profile_.size(); k-- > 0;) {
    const Input& u = profile_[k];
    travel_left_[k] = travel_left_[k + 1] + (std::hypot(u.x(), u.y()) + rho * std::abs(u.z())) * dt;
  }
  // Each point's face values at the start of the substep.
  before_.resize(near_.size());
  for (std::size_t i = 0; i < near_.size(); ++i) before_[i] = cbf_.faceValues(near_[i]);
  State x = State::Zero();
  for (std::size_t k = 0; k < profile_.size() && !near_.empty(); ++k) {
    const Input& u = profile_[k];
    const double mid = x.z() + 0.5 * dt * u.z();
    const double c = std::cos(mid);
    const double s = std::sin(mid);
    x += dt * State(c * u.x() - s * u.y(), s * u.x() + c * u.y(), u.z());
    const double turn = std::abs(u.z()) * dt;
    const double bow = (rho * std::abs(u.z()) + std::hypot(u.x(), u.y())) * std::abs(u.z()) *
                       dt * dt / (8.0 * std::cos(0.5 * turn));
    const double step = travel_left_[k] - travel_left_[k + 1];
    for (std::size_t i = 0; i < near_.size();) {
      const std::array<double, kFaceCount> after =
          cbf_.faceValues(FootprintCbf::bodyFramePoint(x, near_[i]));
      const double h0 = *std::max_element(before_[i].begin(), before_[i].end());
      const double h1 = *std::max_element(after.begin(), after.end());
      const double floor = near_floors_[i] - kRounding;
      // Between its ends the barrier dips at most by the substep's travel below the lower end.
      const double low = std::min(h0, h1) - step <= floor + bow
                             ? minAlongSubstep(before_[i], after, bow)
                             : std::min(h0, h1);
      if (low < floor) return false;
      if (h1 - travel_left_[k + 1] > floor + bow) {
        // Out of reach for the rest of the rollout.
        near_[i] = near_.back();
        near_floors_[i] = near_floors_.back();
        before_[i] = before_.back();
        near_.pop_back();
        near_floors_.pop_back();
        before_.pop_back();
        continue;
      }
      before_[i] = after;
      ++i;
    }
  }
  return true;
}

double StoppingGuard::stoppableFraction(const PointList& surface_points, const Input& velocity,
                                        const Input& command) {
  if (!command.allFinite() || !velocity.allFinite()) return 0.0;
  const double r = reach(velocity, command);
  candidates_.clear();
  candidate_h_.clear();
  candidate_floors_.clear();
  for (const Point2& p : surface_points) {
    const double h = cbf_.barrier(p);
    if (!std::isfinite(h)) continue;  // the fusion hands over finite points only
    const double floor = restFloor(cbf_, p, settings_.ocp);
    if (h - r > floor) continue;  // out of reach of the whole command, so of any part of it
    candidates_.push_back(p);
    candidate_h_.push_back(h);
    candidate_floors_.push_back(floor);
  }
  if (stoppable(velocity, command)) return 1.0;
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (stoppable(velocity, mid * command)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
