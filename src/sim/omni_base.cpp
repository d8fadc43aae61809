#include "iwander_cbmpc/sim/omni_base.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "iwander_cbmpc/core/kinematics.h"

namespace iwander_cbmpc {
namespace sim {

OmniBase::OmniBase(const OmniBaseSettings& settings, const FootprintSettings& footprint,
                   const WorldPose& start, double start_time_s)
    : settings_(settings), footprint_(footprint), pose_(start), time_s_(start_time_s) {
  if (!(settings.acceleration_limit.array() > 0.0).all() || !(settings.max_substep_m > 0.0) ||
      settings.contact_bisection_steps < 0 || !(settings.contact_release_distance >= 0.0)) {
    throw std::invalid_argument("OmniBase: unusable settings");
  }
}

bool OmniBase::step(const World& world, const Input& command, double step_s) {
  if (!(step_s > 0.0) || !command.allFinite()) {
    throw std::invalid_argument("OmniBase::step: step_s must be > 0 and the command finite");
  }
  const Eigen::Vector3d max_change = settings_.acceleration_limit * step_s;
  for (int i = 0; i < 3; ++i) {
    // Within the limit the command is taken exactly (v + (u - v) need not round to u).
    const double change = command[i] - velocity_[i];
    velocity_[i] = std::abs(change) <= max_change[i]
                       ? command[i]
                       : velocity_[i] + std::copysign(max_change[i], change);
  }

  const double free_fraction = freeFraction(world, pose_, velocity_, step_s);
  WorldPose contact_pose = pose_;
  const bool blocked = free_fraction < 1.0;
  const double contact_time = time_s_ + free_fraction * step_s;
  if (!blocked) {
    pose_ = propagate(pose_, velocity_, step_s);
  } else {
    if (free_fraction > 0.0) pose_ = propagate(pose_, velocity_, free_fraction * step_s);
    const WorldPose stopped = pose_;
    contact_pose = stopped;
    Input slide = Input::Zero();
    if (settings_.slide_on_contact) {
      const double rest_s = (1.0 - free_fraction) * step_s;
      const double corner_radius = std::hypot(footprint_.half_length, footprint_.half_width);
      double best_travel = 0.0;
      // Each candidate keeps the channels whose bit is set: (vy, w), (vx, w), vy, vx, w.
      for (const int keep : {0b110, 0b101, 0b010, 0b001, 0b100}) {
        Input candidate = Input::Zero();
        for (int i = 0; i < 3; ++i) {
          if (keep & (1 << i)) candidate[i] = velocity_[i];
        }
        const double travel =
            (candidate.head<2>().norm() + std::abs(candidate.z()) * corner_radius) * rest_s;
        if (!(travel > best_travel)) continue;
        if (freeFraction(world, stopped, candidate, rest_s) < 1.0) continue;
        best_travel = travel;
        slide = candidate;
      }
      if (best_travel > 0.0) pose_ = propagate(stopped, slide, rest_s);
    }
    velocity_ = slide;
  }
  time_s_ += step_s;

  if (blocked && !in_contact_) {
    CollisionEvent event;
    event.time_s = contact_time;
    event.pose = contact_pose;
    // The obstacle met is the nearest one to the stopped footprint.
    world.clearance(contact_pose, footprint_, &event.obstacle);
    collisions_.push_back(event);
    in_contact_ = true;
  } else if (!blocked && in_contact_ &&
             world.clearance(pose_, footprint_) > settings_.contact_release_distance) {
    in_contact_ = false;
  }
  return blocked;
}

double OmniBase::freeFraction(const World& world, const WorldPose& from, const Input& v,
                              double duration) const {
  if (world.collides(from, footprint_)) return 0.0;
  // The Euler move is linear in its fraction s: x + s T g(x, v) = propagate(x, v, s T).
  const State full = propagate(from, v, duration);
  const Eigen::Vector3d delta = full - from;
  const double corner_radius = std::hypot(footprint_.half_length, footprint_.half_width);
  const double travel = delta.head<2>().norm() + std::abs(delta.z()) * corner_radius;
  const int substeps = std::max(1, static_cast<int>(std::ceil(travel / settings_.max_substep_m)));
  double free = 0.0;
  for (int i = 1; i <= substeps; ++i) {
    const double s = static_cast<double>(i) / substeps;
    const State probe = i == substeps ? full : propagate(from, v, s * duration);
    if (world.collides(probe, footprint_)) {
      // Between the last free sub-step and the first colliding one: bisect for the contact.
      if (settings_.contact_bisection_steps == 0) return 0.0;
      double lo = free;
      double hi = s;
      for (int b = 0; b < settings_.contact_bisection_steps; ++b) {
        const double mid = 0.5 * (lo + hi);
        if (world.collides(propagate(from, v, mid * duration), footprint_)) hi = mid;
        else lo = mid;
      }
      return lo;
    }
    free = s;
  }
  return 1.0;
}

}  // namespace sim
}  // namespace iwander_cbmpc
