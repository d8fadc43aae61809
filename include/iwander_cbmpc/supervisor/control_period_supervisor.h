// One control period of the walker, owned by one object: the controller node, the simulator's
// trials (sim::runTrial, hence the protocol and the campaign) and the fuzz harness all call
// runPeriod(), so what the walker does with its inputs is written once. ROS-free: the adapters
// convert messages to core types, measure ages and look up frames; everything after that is here.
//
// A period:
//   1. every input is checked once: each scan's valid beams (perception::validBeamFraction) and
//      whether the fusion accepts it, the adapter's own verdict (a frame other than the mount's),
//      the wrench's plausibility, the stamps (InputHealth);
//   2. the watchdog decides the safety action (core/input_watchdog.h);
//   3. stop: zero. brake: the obstacle-aware brake (obstacle_aware_brake.h) against the last
//      points seen, moved with the walker's own commands since. normal / degrade: the scans are
//      fused and the controller runs against the period's deadline;
//   4. a deadline missed (the steady clock says the work ran past `deadline_s`, or the injected
//      latency does) discards whatever the controller returned and applies the backup: the
//      shifted tail of the last accepted plan when it still satisfies every exact CBF row and
//      input bound for this period's points (for at most max_shifted_plan_periods misses in a
//      row: the user's intention of then is not followed for long), else the obstacle-aware
//      brake. A controller fallback (solver failure, failed re-check) brakes the same way;
//   5. degrade: the LostLidarGuard limits the command (the brake stands in for what it cuts);
//   6. CB-MPC: the StoppingGuard (stopping_guard.h) scales a plan's or shifted plan's command
//      down to what the base can still stop from short of every unthinned surface point;
//   7. the command, always finite and within the input limits, joins the only command history
//      (u_{-1}, u_{-2}), which the controller is handed every period.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/ocp_model.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/variable_admittance.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/supervisor/obstacle_aware_brake.h"
#include "iwander_cbmpc/supervisor/solve_latency_injection.h"
#include "iwander_cbmpc/supervisor/stopping_guard.h"

namespace iwander_cbmpc {
namespace supervisor {

enum class ControllerKind { kCbmpc, kAdmittance };

/// kSteady: the period's work is timed on the steady clock and the solver is stopped at the
/// deadline (the walker). kSimulated: only injected latency counts against the deadline, so a
/// simulated trial gives the same result on a loaded machine as on an idle one (the solver's
/// own budget, solver.max_solve_time_s, still bounds the real time).
enum class TimingMode { kSteady, kSimulated };

struct SupervisorSettings {
  /// The period's command is due this long after the period started [s]; the solve gets what is
  /// left of it. Not in the paper. 80 % of T: the fusion, the checks and the publishing fit in
  /// the rest (about 1 ms on the 2-core VM).
  double deadline_s = 0.08;
  /// Missed deadlines in a row for which the shifted tail of the last accepted plan may stand in
  /// for a solve [periods]; later misses brake. Not in the paper. 3 periods at 0.1 s: a plan
  /// made for a push that has since let go moves the walker at most 0.3 s longer.
  int max_shifted_plan_periods = 3;

  /// The ranges of supervisorSettingsFields() (keys "supervisor.<member>"), and deadline_s
  /// against the control period T = ocp.step_s.
  std::vector<SettingsViolation> validate(double step_s) const;
  /// The walker's envelope (core/safe_envelope.h has the others): deadline_s in [0.3 T, 0.9 T]
  /// (less leaves the solver too little of the period; more, the publishing too little) and
  /// max_shifted_plan_periods <= 5 (0.5 s on a plan of a push that may have ended).
  std::vector<SettingsViolation> checkSafeEnvelope(double step_s) const;
};

/// The field table of SupervisorSettings (core/settings_fields.h), keys as the node's
/// supervisor/* parameters without the prefix.
const std::vector<SettingsField<SupervisorSettings>>& supervisorSettingsFields();

struct SupervisorConfig {
  ControllerKind controller = ControllerKind::kCbmpc;
  CbmpcSettings cbmpc;
  VariableAdmittanceSettings admittance;     ///< the AC baseline
  /// footprint and max_points are taken from cbmpc (one source of truth); the rest as given.
  perception::FusionSettings fusion;
  WatchdogSettings watchdog;
  SupervisorSettings supervisor;
  TimingMode timing = TimingMode::kSteady;
  LatencyInjectionSettings latency_injection;  ///< test hook; off by default

  /// Every violated bound of every part, keys prefixed as the node's parameters are.
  std::vector<SettingsViolation> validate() const;
};

/// One LiDAR's input in this period, as the adapter has it.
struct LidarInput {
  const perception::LaserScan* scan = nullptr;  ///< the last scan received; nullptr: none yet
  /// Changes with every new scan: a rejection is counted once per scan, not once per period.
  std::uint64_t sequence = 0;
  perception::MountPose mount;                  ///< the LiDAR in the base frame (fixed at start)
  double age_s = std::numeric_limits<double>::infinity();  ///< see InputHealth::scan_age_s
  /// Why the adapter rejects the scan before any check here (a frame other than the mount's);
  /// empty when it does not.
  std::string rejection;
};

struct PeriodInput {
  bool armed = false;
  std::string not_armed_reason;
  bool tf_available = false;   ///< the mounts and the FT sensor's transform are known
  std::string tf_error;        ///< why not
  std::string input_origin_fault;  ///< InputHealth::input_origin_fault
  std::array<LidarInput, kLidarCount> lidars;
  Wrench wrench = Wrench::Zero();  ///< base frame, about the base origin [N, N, N m]
  double wrench_age_s = std::numeric_limits<double>::infinity();
  /// Fresh odometry (body frame); unset: the last command stands in for the velocity.
  std::optional<Input> measured_velocity;
  /// InputHealth::max_stamp_lead_s over the inputs in use [s].
  double max_stamp_lead_s = -std::numeric_limits<double>::infinity();
};

enum class PeriodOutcome {
  kStopped,             ///< not armed: zero
  kBraked,              ///< the watchdog braked (SafetyDecision says why)
  kSolved,              ///< CB-MPC plan, no slack
  kSolvedWithSlack,     ///< CB-MPC plan using slack
  kAdmittance,          ///< the AC baseline's command
  kControllerFallback,  ///< the CB-MPC fell back (StepResult::reason); the supervisor braked
  kDeadlineMissed,      ///< the period's work ran past the deadline; the backup is in force
};
const char* toString(PeriodOutcome outcome);

enum class Backup { kNone, kShiftedPlan, kObstacleAwareBrake };
const char* toString(Backup backup);

struct PeriodResult {
  Input command = Input::Zero();   ///< what goes to the motors: finite, within the input limits
  SafetyDecision decision;
  PeriodOutcome outcome = PeriodOutcome::kStopped;
  Backup backup = Backup::kNone;
  BrakeDecision brake;             ///< when backup is kObstacleAwareBrake or the watchdog braked
  std::string message;             ///< why, when the outcome is not a plan or the AC
  /// The CB-MPC's result of this period (also when it came too late), nullptr when it did not
  /// run. Its command is not necessarily the one in force: compare with `command`.
  const StepResult* step = nullptr;
  const PointList* obstacles = nullptr;  ///< the points of this period (fused or carried)
  /// The period's work as counted against the deadline: steady-clock time, or (kSimulated)
  /// the injected delay alone [s].
  double work_time_s = 0.0;
  double injected_delay_s = 0.0;   ///< [s]
  double solve_time_s = 0.0;       ///< the controller's own step time, real [s]
  /// The fraction of the controller's command the stopping guard let through (1: all of it).
  double stoppable_fraction = 1.0;
  std::array<double, kLidarCount> valid_fraction{};     ///< of each LiDAR's scan; 0 if rejected
  std::array<std::string, kLidarCount> rejection;       ///< "" when accepted
  /// True in the first period that saw this rejection of this scan (log it then).
  std::array<bool, kLidarCount> new_rejection{};
};

/// Cumulative since construction.
struct SupervisorCounters {
  std::array<std::uint64_t, kLidarCount> scans_rejected{};
  std::uint64_t deadline_misses = 0;
  std::uint64_t shifted_plan_periods = 0;
  std::uint64_t obstacle_aware_brakes = 0;
  std::uint64_t brakes_below_floor = 0;   ///< brakes that could not keep every floor
  std::uint64_t controller_fallbacks = 0;
  std::uint64_t stopping_guard_periods = 0;  ///< CB-MPC commands the stopping guard scaled down
  std::uint64_t commands_clamped = 0;     ///< a controller command beyond the limits (never)
};

class ControlPeriodSupervisor {
 public:
  /// Throws std::invalid_argument with describe(config.validate()) on invalid settings.
  /// `solver` replaces the CB-MPC's SLSQP solver (a test puts a failing one in).
  explicit ControlPeriodSupervisor(const SupervisorConfig& config,
                                   std::unique_ptr<OcpSolver> solver = nullptr);

  /// One period that started at `period_start` (steady clock; kSimulated ignores it).
  const PeriodResult& runPeriod(const PeriodInput& input,
                                SteadyClock::time_point period_start = SteadyClock::now());

  /// Test hook: replaces the solve latency injection from the next period on (probability 0
  /// turns it off). Throws std::invalid_argument on invalid settings.
  void setLatencyInjection(const LatencyInjectionSettings& settings);

  /// The walker is at rest and the history is forgotten (a new trial).
  void reset();

  const SupervisorConfig& config() const { return config_; }
  const SupervisorCounters& counters() const { return counters_; }
  /// u_{-1}: the last command handed out.
  const Input& lastCommand() const { return history_[0]; }
  /// Every point fused this period, for display (empty when nothing was fused).
  const PointList& fusedCloud() const { return fusion_.fused(); }

 private:
  void checkInputs(const PeriodInput& input, InputHealth& health);
  void carryKnownPoints();
  void runController(const PeriodInput& input, SteadyClock::time_point period_start,
                     SteadyClock::time_point deadline);
  /// The backup of a missed deadline.
  void applyBackup(const char* why);
  void applyBrake(Backup backup);
  bool shiftedPlanIsSafe();
  void finish();

  SupervisorConfig config_;
  std::unique_ptr<CbmpcController> cbmpc_;
  std::unique_ptr<VariableAdmittance> baseline_;
  perception::ScanFusion fusion_;
  OcpModel model_;
  ObstacleAwareBrake brake_;
  StoppingGuard stopping_guard_;
  PointList surface_points_;     ///< this period's unthinned surface points (the guard's)
  std::optional<SolveLatencyInjection> injection_;
  std::optional<LostLidarGuard> lost_lidar_guard_;

  std::array<Input, 2> history_{{Input::Zero(), Input::Zero()}};  ///< u_{-1}, u_{-2}
  PointList known_points_;   ///< the last points seen, in the base frame now
  PointKinds known_kinds_;  ///< per known point: what it stands for
  InputSequence accepted_plan_;  ///< the last CB-MPC plan put in force (empty: none)
  int plan_age_ = 0;             ///< periods since accepted_plan_ was made
  int misses_in_a_row_ = 0;
  OcpData check_data_;           ///< the shifted plan's check
  InputSequence candidate_;
  std::vector<double> zero_slack_;
  Rollout rollout_;
  std::array<std::uint64_t, kLidarCount> rejection_counted_{};  ///< sequence last counted
  PeriodResult result_;
  SupervisorCounters counters_;
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
