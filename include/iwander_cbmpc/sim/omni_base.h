// The simulated omnidirectional base: follows the commanded body velocity under
// per-channel acceleration limits, moves with the Euler model of core/kinematics.h (paper
// Eq. (2)), and does not pass through the World.
//
// Per step of length T:  v_{k+1} = v_k + clamp(u_k - v_k, -A T, A T)   (A per channel)
//                        x_{k+1} = x_k + s T g(x_k, v_{k+1})            (core::propagate)
// with s = 1 when the whole move is collision-free. A move is checked along its path (sub-steps
// at most max_substep_m of corner travel apart, so a thin wall cannot be jumped), and a move
// that would make the footprint overlap or touch an obstacle is not taken past the last
// collision-free sub-step: s is the largest collision-free fraction found by bisection
// (contact_bisection_steps = 0 rejects the whole move).
//
// Sliding (slide_on_contact): a frame pushed against a box does not stick to it; it slides
// along it. For the rest of a blocked step the base keeps the body channels that do not push
// into the obstacle: of the moves with vx, vy or omega (or two of them) zeroed, the one that
// stays collision-free for the rest of the step and travels furthest (planar distance plus
// |d theta| times the corner radius) is taken, and its velocity is the base's. Without a free
// one (or with slide_on_contact false) the base stops and its velocity is zeroed.
//
// Contacts: a step whose move was blocked is in contact. A contact begins (and is recorded as
// one CollisionEvent) on the first blocked step after a free stretch; it ends only once a step
// is free AND the clearance exceeds contact_release_distance, so a user pushing into a wall for
// seconds, or a base creeping along it, is one collision, not one per step.
#pragma once

#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {

/// Not in the paper: the paper gives the drive's velocity limits (OcpSettings::input_limit), not
/// its accelerations; the defaults equal the braking deceleration of BrakingSettings.
struct OmniBaseSettings {
  Eigen::Vector3d acceleration_limit{1.0, 1.0, 2.0};  ///< A [m/s^2, m/s^2, rad/s^2], > 0
  double max_substep_m = 0.01;          ///< largest corner travel between collision checks [m]
  int contact_bisection_steps = 20;     ///< 0: a blocked move is rejected whole
  double contact_release_distance = 0.01;  ///< clearance that ends a contact [m]
  bool slide_on_contact = true;         ///< false: a blocked base stops dead
};

/// One new contact: when and where the base stopped, and the obstacle it met.
struct CollisionEvent {
  double time_s = 0.0;                  ///< time of the contact within the step [s]
  WorldPose pose = WorldPose::Zero();   ///< last collision-free pose [m, m, rad]
  int obstacle = -1;                    ///< index into World::obstacles()
};

class OmniBase {
 public:
  /// Throws std::invalid_argument on non-positive limits or substep, negative bisection steps.
  OmniBase(const OmniBaseSettings& settings, const FootprintSettings& footprint,
           const WorldPose& start, double start_time_s = 0.0);

  /// Advances one period of step_s [s] > 0 under the body command [m/s, m/s, rad/s]. Returns
  /// true when the move was blocked. A base that starts a step in collision does not move.
  bool step(const World& world, const Input& command, double step_s);

  const WorldPose& pose() const { return pose_; }
  const Input& velocity() const { return velocity_; }  ///< body frame [m/s, m/s, rad/s]
  double time() const { return time_s_; }              ///< [s]
  bool inContact() const { return in_contact_; }
  const std::vector<CollisionEvent>& collisions() const { return collisions_; }

 private:
  /// Largest fraction s in [0, 1] of the move from `from` under the body velocity `v` for
  /// `duration` whose path is collision-free (sub-steps, then bisection); 0 if `from` collides.
  double freeFraction(const World& world, const WorldPose& from, const Input& v,
                      double duration) const;

  OmniBaseSettings settings_;
  FootprintSettings footprint_;
  WorldPose pose_;
  Input velocity_ = Input::Zero();
  double time_s_;
  bool in_contact_ = false;
  std::vector<CollisionEvent> collisions_;
};

}  // namespace sim
}  // namespace iwander_cbmpc
