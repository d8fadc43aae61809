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

  // The Euler move is linear in its fraction s: x + s T g(x, v) = propagate(x, v, s T).
  const State full = propagate(pose_, velocity_, step_s);
  const Eigen::Vector3d delta = full - pose_;
  const double corner_radius = std::hypot(footprint_.half_length, footprint_.half_width);
  const double travel = delta.head<2>().norm() + std::abs(delta.z()) * corner_radius;
  const int substeps = std::max(1, static_cast<int>(std::ceil(travel / settings_.max_substep_m)));

  double free_fraction = 0.0;
  bool blocked = world.collides(pose_, footprint_);
  if (!blocked) {
    for (int i = 1; i <= substeps; ++i) {
      const double s = static_cast<double>(i) / substeps;
      const State probe = i == substeps ? full : propagate(pose_, velocity_, s * step_s);
      if (world.collides(probe, footprint_)) {
        blocked = true;
        break;
      }
      free_fraction = s;
    }
  }
  if (blocked && free_fraction < 1.0 && !world.collides(pose_, footprint_)) {
    // Between the last free sub-step and the first colliding one: the base stops at contact.
    double lo = free_fraction;
    double hi = free_fraction + 1.0 / substeps;
    for (int i = 0; i < settings_.contact_bisection_steps; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (world.collides(propagate(pose_, velocity_, mid * step_s), footprint_)) hi = mid;
      else lo = mid;
    }
    if (settings_.contact_bisection_steps == 0) lo = 0.0;
    free_fraction = lo;
  }

  const double contact_time = time_s_ + free_fraction * step_s;
  if (blocked) {
    if (free_fraction > 0.0) pose_ = propagate(pose_, velocity_, free_fraction * step_s);
    velocity_.setZero();
  } else {
    pose_ = full;
  }
  time_s_ += step_s;

  if (blocked && !in_contact_) {
    CollisionEvent event;
    event.time_s = contact_time;
    event.pose = pose_;
    // The obstacle met is the nearest one to the stopped footprint.
    world.clearance(pose_, footprint_, &event.obstacle);
    collisions_.push_back(event);
    in_contact_ = true;
  } else if (!blocked && in_contact_ &&
             world.clearance(pose_, footprint_) > settings_.contact_release_distance) {
    in_contact_ = false;
  }
  return blocked;
}

}  // namespace sim
}  // namespace iwander_cbmpc
