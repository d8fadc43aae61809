// A ROS-free simulated user standing in the walker: it produces the wrench the
// trunk-support FT sensor would measure, in the base frame, from a walking intention. It stands in
// for the paper's two tasks (Sec. IV): the sighted user walking the U-shaped corridor along
// waypoints, and the blindfolded user pushing from A toward B who cannot see the obstacle.
//
// Model, evaluated at every call (time t [s], walker pose (p, theta) in the world frame, walker
// body velocity u = [vx, vy, omega]; R(theta) rotates body into world):
//
//   1. Wish (behaviour, world frame): a velocity w [m/s] and a heading psi_d [rad].
//        sighted:     w = v_pref * s_path * s_clear * s_turn * e_wp, psi_d = atan2(e_wp),
//                     e_wp the unit vector toward the current waypoint,
//                     s_path  = min(1, remaining path length / slowdown_distance),
//                     s_clear = clamp((c - c_stop) / (c_slow - c_stop), 0, 1) (NaN: 0),
//                     c_stop = clearance_stop, c_slow = clearance_slow [m],
//                     c = clearanceAhead(pose, e_wp) [m] given by the caller (what the user sees),
//                     s_turn = max(0, cos(psi_d - theta)): a person turns toward where they
//                     go before walking there (no forward wish at 90 deg heading error).
//        blindfolded: w = v_pref * min(1, |B - p| / slowdown_distance) * e_B, psi_d = atan2(e_B),
//                     plus the probing of step 5 when blocked.
//   2. Intention v_i [m/s]: follows the wish with the acceleration a person of mass m can give
//      their own body with the largest force they push with:
//        |dv_i/dt| <= max_force / mass.
//      On the first call v_i = w: the trial starts with the user already decided to walk.
//   3. Target wrench (world frame), a spring-damper toward the intention:
//        F* = K_v (v_i - R(theta) [vx, vy]) + D_ff v_i,   |F*| <= max_force   (norm, planar)
//        tau* = K_theta wrap(psi_d - theta),               |tau*| <= max_torque
//      D_ff compensates the admittance's damping: with the walker's admittance M v' = F - D v
//      and D_ff = D the free walker settles exactly at v_i, as a person's push settles at what
//      they want to walk at; K_v is the stiffness of their correction.
//   4. Reaction delay: a first-order lag of time constant tau_r on (F*, tau*), discretised
//      exactly for a target held over the interval dt since the previous call:
//        F <- F + (1 - exp(-dt / tau_r)) (F* - F)       (63.2 % of a step after one tau_r)
//      The lag starts at zero (the user is not pushing before the first call).
//   5. Blindfolded probing: the user feels blocked when the walker's speed along the intention,
//      (R u_xy) . v_i / |v_i|, stays below blocked_speed_ratio |v_i| for blocked_time_s in a row
//      (a free walker starting from rest is past that speed after 0.31 s with the defaults).
//      It then probes for probe_duration_s: forward wish min(probe_forward_ratio v_pref, the
//      slowed-down speed) along e_B plus a sidestep wish of probe_amplitude along the left
//      normal n of e_B, to the left in the first probe, to the right in the second, and so on
//      (a person who meets an unseen obstacle steps one way and keeps going; alternating within
//      one probe would cancel out). Afterwards it pushes toward B again (and probes again if
//      still blocked). A probe fails when it brought the walker less than probe_progress_m
//      closer to B. After a failed probe to each side in a row (blocked in every probed
//      direction: a pocket) the user backs out: for backup_duration_s it wishes backup_speed
//      away from B and a heading turned by backup_turn_rad from B's direction (to the left
//      after the first such back-up, to the right after the next, ...), then pushes toward B
//      again. Without it a walker held in a pocket by its barriers stays there forever.
//   6. Output: the gait's force ripple, gait_force_amplitude sin(2 pi f t + phi) along the
//      walker's body x (fore-aft, at the step frequency f = gait_frequency_hz) and the same
//      amplitude at f / 2 along body y (the lateral sway of each stride), phi = gait_phase_rad;
//      Gaussian noise N(0, force_noise_std^2) on Fx and Fy, N(0, torque_noise_std^2) on
//      tau_z (a seeded std::mt19937; nothing is drawn when the std is 0); the force limited
//      again to max_force and the torque to max_torque (a person's strength does not grow with
//      tremor), the force rotated into the base frame: F_base = R(theta)^T F.
//   The goal (blindfolded: B; sighted: the last waypoint) is reached when the walker's centre is
//   within goal_tolerance of it; the user then wishes zero velocity (so the target wrench
//   brakes a moving walker and is zero at rest) and no heading; this latches until reset().
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/sim/point_world.h"

namespace iwander_cbmpc {
namespace sim {

/// Parameters of the simulated user. None is in the paper (it reports human subjects); values
/// are those of a slow, deliberate walker user, chosen so that the default user driving the
/// paper's admittance (M = D = 20) walks at its preferred speed without saturating.
struct SimulatedUserSettings {
  /// m: body mass [kg]; with max_force it bounds how fast the intention changes (step 2).
  double mass = 70.0;
  /// v_pref: walking speed the user wants [m/s]; below the walker's 1 m/s drive limit.
  double preferred_speed = 0.8;
  /// K_v: stiffness of the velocity correction [N s/m].
  double velocity_gain = 40.0;
  /// D_ff: feedforward on the intention [N s/m]; equal to the admittance damping D.
  double damping_compensation = 20.0;
  /// K_theta: torque per heading error [N m/rad]; with the paper's rotational admittance
  /// (20, 20) the heading settles with damping ratio 0.71.
  double heading_gain = 10.0;
  double max_force = 60.0;   ///< limit of |[Fx, Fy]| [N]
  double max_torque = 8.0;   ///< limit of |tau_z| [N m]
  /// tau_r: time constant of the reaction (step 4) [s]; 0 reacts instantly.
  double reaction_delay_s = 0.3;
  double force_noise_std = 1.0;   ///< per axis [N]; 0 makes the user deterministic
  double torque_noise_std = 0.1;  ///< [N m]
  double goal_tolerance = 0.15;      ///< reached within this of the goal [m]
  double waypoint_tolerance = 0.3;   ///< sighted: next waypoint within this [m]
  double slowdown_distance = 1.0;    ///< speed ~ remaining distance below this [m]
  double clearance_slow = 1.0;       ///< sighted: slows when the clearance ahead is below [m]
  double clearance_stop = 0.2;       ///< sighted: stops when the clearance ahead is below [m]
  /// Blindfolded: blocked while progress < ratio * intended speed ...
  double blocked_speed_ratio = 0.3;
  double blocked_time_s = 1.5;        ///< ... for this long [s]
  double probe_amplitude = 0.5;       ///< sidestep intended speed while probing [m/s]
  double probe_duration_s = 5.0;      ///< how long one probe lasts [s]
  double probe_forward_ratio = 0.3;   ///< forward intention while probing, fraction of v_pref
  /// A probe that brought the walker less than this closer to B failed [m].
  double probe_progress_m = 0.2;
  double backup_speed = 0.3;          ///< wished speed away from B when backing out [m/s]
  double backup_duration_s = 3.0;     ///< how long one back-up lasts [s]
  double backup_turn_rad = 0.6;       ///< heading offset from B while backing out [rad]
  /// Gait ripple (step 6): amplitude [N] (0: none), step frequency [Hz], phase [rad].
  double gait_force_amplitude = 0.0;
  double gait_frequency_hz = 1.6;
  double gait_phase_rad = 0.0;
  std::uint32_t seed = 1;             ///< seed of the noise generator

  /// Every violated bound (keys "user.<field>"); empty when usable.
  std::vector<SettingsViolation> validate() const;
};

/// What the sighted user sees: the free distance [m] from the walker at `pose` (world) to the
/// nearest obstacle along the unit world-frame `direction` it wants to walk in; +infinity
/// when nothing is in the way. The caller decides how it is measured (ray from the footprint's
/// edge, LiDAR, ...).
using ClearanceAhead =
    std::function<double(const WorldPose& pose, const Eigen::Vector2d& direction)>;

class SimulatedUser {
 public:
  enum class Mode { kWalking, kProbing, kBackingUp, kReached };

  /// A user who sees: walks through `waypoints` (world frame [m], at least one) in order.
  /// An empty `clearance_ahead` means nothing is ever in the way. Throws std::invalid_argument
  /// on invalid settings, no waypoint or a non-finite one.
  static SimulatedUser sighted(const SimulatedUserSettings& settings,
                               std::vector<Point2> waypoints, ClearanceAhead clearance_ahead);
  /// A blindfolded user pushing toward `goal` (world frame [m]); probes when blocked. Throws
  /// std::invalid_argument on invalid settings or a non-finite goal.
  static SimulatedUser blindfolded(const SimulatedUserSettings& settings, const Point2& goal);

  /// The FT wrench [Fx N, Fy N, tau_z N m] in the base frame at `time_s` [s] for the walker at
  /// `walker_pose_world` [m, m, rad] moving with `walker_velocity_body` [m/s, m/s, rad/s].
  /// Calls must come in non-decreasing time; an earlier time is taken as no time passing.
  Wrench wrench(double time_s, const Eigen::Vector3d& walker_pose_world,
                const Input& walker_velocity_body);

  bool reachedGoal() const { return mode_ == Mode::kReached; }
  /// Back to the state before the first call: first waypoint, no push, noise re-seeded.
  void reset();

  Mode mode() const { return mode_; }
  /// Sighted: index of the waypoint walked to (blindfolded: 0).
  std::size_t currentWaypoint() const { return waypoint_; }
  /// Number of probes started since reset() (blindfolded).
  int probeCount() const { return probe_count_; }
  /// Number of back-ups started since reset() (blindfolded).
  int backupCount() const { return backup_count_; }
  /// The intention v_i of step 2 [m/s, world frame].
  const Eigen::Vector2d& intendedVelocity() const { return intention_; }
  const SimulatedUserSettings& settings() const { return settings_; }

 private:
  SimulatedUser(const SimulatedUserSettings& settings, std::vector<Point2> waypoints,
                ClearanceAhead clearance_ahead, bool blindfolded);

  // Step 1 and 5: the wished velocity [m/s] and heading [rad]; advances the waypoint index,
  // the reached latch and the probing state.
  void wish(double time_s, const WorldPose& pose, Eigen::Vector2d& velocity, double& heading,
            bool& has_heading);
  double remainingPath(const Point2& position) const;

  SimulatedUserSettings settings_;
  std::vector<Point2> waypoints_;  // blindfolded: the goal only
  ClearanceAhead clearance_ahead_;
  bool blindfolded_;

  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool started_ = false;
  double last_time_s_ = 0.0;
  Mode mode_ = Mode::kWalking;
  std::size_t waypoint_ = 0;
  Eigen::Vector2d intention_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d force_ = Eigen::Vector2d::Zero();  // lagged, world frame [N]
  double torque_ = 0.0;                              // lagged [N m]
  double blocked_s_ = 0.0;
  double probe_start_s_ = 0.0;
  double probe_start_distance_ = 0.0;  // to B when the probe started [m]
  int probe_count_ = 0;
  int failed_probes_in_row_ = 0;
  double backup_start_s_ = 0.0;
  int backup_count_ = 0;
  double last_heading_ = 0.0;
};

}  // namespace sim
}  // namespace iwander_cbmpc
