// One trial in the simulator, without ROS: a simulated user pushes the walker through a world;
// both LiDARs are ray-cast at 40 Hz, fused (perception/scan_fusion.h) and handed to the
// controller every period T; the base integrates the command with its acceleration limits and
// counts collisions. The same loop serves the demo, the tests, the closed-loop benchmark and
// the protocol runner.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/metrics.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/world.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

namespace iwander_cbmpc {
namespace sim {

enum class ControllerKind { kCbmpc, kAdmittance };
const char* toString(ControllerKind kind);
/// "cbmpc" or "admittance"; false for anything else.
bool parseControllerKind(const std::string& text, ControllerKind& kind);

/// Blindfolded: pushes toward the world's goal B, cannot see. Sighted: walks the world's
/// route and slows for what it sees ahead (sim::clearanceAhead).
enum class UserBehaviour { kBlindfolded, kSighted };
const char* toString(UserBehaviour behaviour);
/// "blindfolded" or "sighted"; false for anything else.
bool parseUserBehaviour(const std::string& text, UserBehaviour& behaviour);

struct TrialSettings {
  ControllerKind controller = ControllerKind::kCbmpc;
  UserBehaviour behaviour = UserBehaviour::kBlindfolded;
  CbmpcSettings cbmpc;                      ///< also the AC's footprint, limits and period
  VariableAdmittanceSettings admittance;    ///< the AC baseline
  SimulatedUserSettings user;               ///< its seed is replaced by `seed`
  OmniBaseSettings base;                    ///< the drive's acceleration limits and contacts
  /// The control period's deadline and backup. The trial runs the supervisor in
  /// TimingMode::kSimulated: the machine's load does not change a trial.
  supervisor::SupervisorSettings supervisor;
  /// Seeded solve latency (a test hook, off by default); its seed is mixed with `seed`.
  supervisor::LatencyInjectionSettings latency_injection;
  std::uint32_t seed = 1;                   ///< LiDAR noise and user noise
  double timeout_s = 40.0;                  ///< give up after this much simulated time [s]
  double start_time_s = 1000.0;             ///< nothing may depend on time starting at zero [s]
  bool record_samples = true;               ///< keep the 40 Hz time series in the result
};

/// Points nearer than this to the footprint count as guarded by their face [m].
constexpr double kGuardDistance = 0.30;

/// One base step (40 Hz) of a trial.
struct TrialSample {
  double time_s = 0.0;                  ///< since the start of the trial [s]
  WorldPose pose = WorldPose::Zero();   ///< world frame [m, m, rad]
  Input velocity = Input::Zero();       ///< base, body frame [m/s, m/s, rad/s]
  Input command = Input::Zero();        ///< the controller's command held over this step
  Wrench wrench = Wrench::Zero();       ///< the user's FT wrench, base frame [N, N, N m]
  double clearance = 0.0;               ///< footprint to world, exact [m]
  double slack = 0.0;                   ///< CB-MPC: max slack of the plan in force (AC: 0)
  /// CB-MPC: bit f set when face f (core Face: 0 front, 1 back, 2 left, 3 right) is the argmax
  /// face of a point within kGuardDistance of the footprint at this step; AC: 0.
  int active_faces = 0;
  double solve_time_ms = 0.0;           ///< of the controller step in force (AC: 0)
  bool fallback = false;                ///< CB-MPC braked in the step in force
  bool deadline_missed = false;         ///< the supervisor's backup was in force
  /// The fraction of the CB-MPC's command the stopping guard let through (1: all of it; AC: 1).
  double stoppable_fraction = 1.0;
};

struct TrialResult {
  bool reached_goal = false;
  double duration_s = 0.0;        ///< until the goal was reached, or the timeout
  std::vector<CollisionEvent> collisions;  ///< each new contact of the footprint with the world
  double min_clearance = 0.0;     ///< footprint to world over the trial [m]; < 0 never happens
  double max_slack = 0.0;
  int fallbacks = 0;              ///< CB-MPC fallbacks (the supervisor braked)
  std::string last_fallback;      ///< reason and message of the last one
  int deadline_misses = 0;        ///< periods whose solve came too late (injected latency)
  int shifted_plan_periods = 0;   ///< of those, periods on the last plan's shifted tail
  int brakes_below_floor = 0;     ///< obstacle-aware brakes that could not keep every floor
  int stopping_guard_periods = 0; ///< CB-MPC commands the stopping guard scaled down
  double path_length = 0.0;       ///< [m]
  std::vector<double> solve_times_ms;  ///< one per control period (AC: its step time)
  std::vector<WorldPose> trajectory;   ///< one pose per control period
  std::vector<TrialSample> samples;    ///< 40 Hz, when record_samples
  TrialMetrics metrics;                ///< the paper's metrics over the 40 Hz samples
  Point2 goal = Point2::Zero();        ///< where the user was going [m]
  double final_distance_to_goal = 0.0; ///< [m]
};

/// The fusion settings of a simulated trial: the controller's footprint and point count, and
/// the user's legs (which move with the walker) as a self-hit box.
perception::FusionSettings trialFusionSettings(const CbmpcSettings& cbmpc, const LegModel& legs);

/// Throws std::invalid_argument if the world has no goal (or, for a sighted user, no route),
/// or on invalid settings.
TrialResult runTrial(const WorldFile& world, const TrialSettings& settings);

/// The 40 Hz time series of `samples` as CSV with a header line: t, x, y, theta, vx, vy, omega,
/// cmd_vx, cmd_vy, cmd_omega, fx, fy, tau, clearance, slack, active_faces, solve_ms, fallback,
/// guard (TrialSample::stoppable_fraction).
/// Returns false when the file cannot be written.
bool writeSamplesCsv(const std::string& path, const std::vector<TrialSample>& samples);

}  // namespace sim
}  // namespace iwander_cbmpc
