#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include <Eigen/Geometry>

#include "iwander_cbmpc/core/braking.h"

namespace iwander_cbmpc {
namespace supervisor {

const char* toString(PeriodOutcome outcome) {
  switch (outcome) {
    case PeriodOutcome::kStopped: return "stopped";
    case PeriodOutcome::kBraked: return "braked";
    case PeriodOutcome::kSolved: return "solved";
    case PeriodOutcome::kSolvedWithSlack: return "solved with slack";
    case PeriodOutcome::kAdmittance: return "admittance";
    case PeriodOutcome::kControllerFallback: return "controller fallback";
    case PeriodOutcome::kDeadlineMissed: return "deadline missed";
  }
  return "unknown";
}

const char* toString(Backup backup) {
  switch (backup) {
    case Backup::kNone: return "none";
    case Backup::kShiftedPlan: return "shifted plan";
    case Backup::kObstacleAwareBrake: return "obstacle-aware brake";
  }
  return "unknown";
}

const std::vector<SettingsField<SupervisorSettings>>& supervisorSettingsFields() {
  using S = SupervisorSettings;
  static const std::vector<SettingsField<S>> table = {
      {positiveField("deadline_s", 1, "s", "-", "not in paper",
                     "the period's command is due this long after the period starts"),
       IWANDER_FIELD_SCALAR(S, deadline_s)},
      {integerField("max_shifted_plan_periods", 0, 1000, "periods", "-", "not in paper",
                    "missed deadlines in a row on the last plan's tail, then brake"),
       IWANDER_FIELD_SCALAR(S, max_shifted_plan_periods)},
  };
  return table;
}

std::vector<SettingsViolation> SupervisorSettings::validate(double step_s) const {
  std::vector<SettingsViolation> v;
  checkFields(supervisorSettingsFields(), *this, v);
  for (auto& x : v) x.key = "supervisor." + x.key;
  if (v.empty() && !(deadline_s < step_s)) {
    v.push_back({"supervisor.deadline_s",
                 "must be < ocp.step_s (the command is due within its period) [s]"});
  }
  return v;
}

std::vector<SettingsViolation> SupervisorSettings::checkSafeEnvelope(double step_s) const {
  std::vector<SettingsViolation> v;
  if (!(deadline_s >= 0.3 * step_s && deadline_s <= 0.9 * step_s)) {
    v.push_back({"supervisor.deadline_s",
                 "outside the safe envelope [0.3, 0.9] x ocp.step_s: the solve or the publishing "
                 "would get too little of the period"});
  }
  if (max_shifted_plan_periods > 5) {
    v.push_back({"supervisor.max_shifted_plan_periods",
                 "outside the safe envelope [0, 5]: a plan of a push that may have ended would be "
                 "followed for more than 0.5 s"});
  }
  return v;
}

namespace {

perception::FusionSettings fusionOf(const SupervisorConfig& c) {
  perception::FusionSettings f = c.fusion;
  f.footprint = c.cbmpc.footprint;
  f.max_points = c.cbmpc.ocp.max_obstacles;
  return f;
}

void append(std::vector<SettingsViolation>& to, const std::vector<SettingsViolation>& from,
            const char* prefix) {
  for (SettingsViolation v : from) {
    v.key = prefix + v.key;
    to.push_back(std::move(v));
  }
}

const SupervisorConfig& requireValid(const SupervisorConfig& config) {
  const auto violations = config.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid supervisor settings: " + describe(violations));
  }
  return config;
}

// The points of the last period, in the base frame one period of command `u` later.
void movePoints(PointList& points, const Input& u, double step_s) {
  const double dtheta = u.z() * step_s;
  const double mid = 0.5 * dtheta;
  const Eigen::Vector2d d(step_s * (std::cos(mid) * u.x() - std::sin(mid) * u.y()),
                          step_s * (std::sin(mid) * u.x() + std::cos(mid) * u.y()));
  const Eigen::Rotation2Dd back(-dtheta);
  for (Point2& p : points) p = back * (p - d);
}

double seconds(SteadyClock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

std::vector<SettingsViolation> SupervisorConfig::validate() const {
  std::vector<SettingsViolation> v = cbmpc.validate();
  append(v, iwander_cbmpc::validate(admittance), "admittance_baseline.");
  append(v, fusionOf(*this).validate(), "fusion.");
  append(v, watchdog.validate(), "watchdog.");
  append(v, supervisor.validate(cbmpc.ocp.step_s), "");
  append(v, latency_injection.validate(), "");
  return v;
}

ControlPeriodSupervisor::ControlPeriodSupervisor(const SupervisorConfig& config,
                                                 std::unique_ptr<OcpSolver> solver)
    : config_(requireValid(config)),
      fusion_(fusionOf(config_)),
      model_(config_.cbmpc.ocp, config_.cbmpc.footprint),
      brake_(config_.cbmpc),
      stopping_guard_(config_.cbmpc) {
  if (config_.controller == ControllerKind::kCbmpc) {
    cbmpc_ = std::make_unique<CbmpcController>(config_.cbmpc, std::move(solver));
  } else {
    baseline_ = std::make_unique<VariableAdmittance>(config_.admittance, config_.cbmpc.footprint,
                                                     config_.cbmpc.ocp.input_limit);
  }
  if (config_.latency_injection.enabled()) injection_.emplace(config_.latency_injection);
  const int n = config_.cbmpc.ocp.horizon_steps;
  const auto max_points = static_cast<std::size_t>(config_.cbmpc.ocp.max_obstacles);
  known_points_.reserve(max_points);
  known_kinds_.reserve(max_points);
  accepted_plan_.reserve(n);
  candidate_.reserve(n);
  zero_slack_.assign(n, 0.0);
  check_data_.reference.assign(n + 1, State::Zero());
  check_data_.obstacles.reserve(max_points);
  check_data_.barrier_floor.reserve(max_points);
  check_data_.point_kinds.reserve(max_points);
  check_data_.row_face = config_.cbmpc.ocp.row_face;
  result_.message.reserve(256);
}

void ControlPeriodSupervisor::setLatencyInjection(const LatencyInjectionSettings& settings) {
  injection_.reset();
  if (settings.enabled()) injection_.emplace(settings);
  config_.latency_injection = settings;
}

void ControlPeriodSupervisor::reset() {
  history_ = {Input::Zero(), Input::Zero()};
  known_points_.clear();
  known_kinds_.clear();
  accepted_plan_.clear();
  plan_age_ = 0;
  misses_in_a_row_ = 0;
  if (cbmpc_) cbmpc_->reset();
  fusion_.clear();
}

void ControlPeriodSupervisor::checkInputs(const PeriodInput& in, InputHealth& health) {
  health.armed = in.armed;
  health.not_armed_reason = in.not_armed_reason;
  health.tf_available = in.tf_available;
  health.input_origin_fault = in.input_origin_fault;
  health.wrench_age_s = in.wrench_age_s;
  health.wrench_force_n = std::hypot(in.wrench.x(), in.wrench.y());
  health.wrench_torque_nm = std::abs(in.wrench.z());
  if (!in.wrench.allFinite()) health.wrench_force_n = HUGE_VAL;  // implausible, not zero
  health.max_stamp_lead_s = in.max_stamp_lead_s;
  for (int l = 0; l < kLidarCount; ++l) {
    const LidarInput& lidar = in.lidars[l];
    health.scan_age_s[l] = lidar.age_s;
    result_.new_rejection[l] = false;
    result_.rejection[l].clear();
    result_.valid_fraction[l] = 0.0;
    if (lidar.scan == nullptr) continue;  // never received: its age says so
    std::string& why = result_.rejection[l];
    why = lidar.rejection;
    if (why.empty() && in.tf_available) {
      const perception::ScanError error = fusion_.check(*lidar.scan, lidar.mount);
      if (error != perception::ScanError::kOk) why = perception::toString(error);
    }
    if (why.empty()) {
      result_.valid_fraction[l] =
          perception::validBeamFraction(lidar.scan->ranges, lidar.scan->range_min,
                                        lidar.scan->range_max);
    } else if (rejection_counted_[l] != lidar.sequence) {
      rejection_counted_[l] = lidar.sequence;
      ++counters_.scans_rejected[l];
      result_.new_rejection[l] = true;
    }
  }
  health.scan_valid_fraction = result_.valid_fraction;
  health.scan_rejection = result_.rejection;
}

void ControlPeriodSupervisor::carryKnownPoints() {
  // The last command moved the walker for one period: the points it saw move the other way.
  movePoints(known_points_, history_[0], config_.cbmpc.ocp.step_s);
}

const PeriodResult& ControlPeriodSupervisor::runPeriod(const PeriodInput& in,
                                                       SteadyClock::time_point period_start) {
  const auto deadline = period_start + std::chrono::duration_cast<SteadyClock::duration>(
                                           std::chrono::duration<double>(config_.supervisor.deadline_s));
  result_.step = nullptr;
  result_.backup = Backup::kNone;
  result_.message.clear();
  result_.injected_delay_s = 0.0;
  result_.solve_time_s = 0.0;
  result_.work_time_s = 0.0;
  result_.brake = BrakeDecision();
  result_.stoppable_fraction = 1.0;
  carryKnownPoints();
  ++plan_age_;

  InputHealth health;
  checkInputs(in, health);
  result_.decision = decideSafetyAction(config_.watchdog, health);
  if (!in.tf_available && !in.tf_error.empty()) result_.decision.reason += ": " + in.tf_error;
  if (in.tf_available && !lost_lidar_guard_) {
    // Which motion a lost LiDAR leaves unseen follows from the mounts.
    lost_lidar_guard_.emplace(std::array<Eigen::Vector2d, kLidarCount>{
        Eigen::Vector2d(in.lidars[0].mount.x, in.lidars[0].mount.y),
        Eigen::Vector2d(in.lidars[1].mount.x, in.lidars[1].mount.y)});
  }
  result_.obstacles = &known_points_;

  switch (result_.decision.action) {
    case SafetyAction::kStop:
      result_.command.setZero();
      result_.outcome = PeriodOutcome::kStopped;
      result_.message = result_.decision.reason;
      accepted_plan_.clear();
      break;
    case SafetyAction::kBrake:
      result_.outcome = PeriodOutcome::kBraked;
      result_.message = result_.decision.reason;
      accepted_plan_.clear();
      applyBrake(Backup::kNone);
      break;
    case SafetyAction::kNormal:
    case SafetyAction::kDegrade:
      runController(in, period_start, deadline);
      break;
  }
  finish();
  if (config_.timing == TimingMode::kSteady) {
    result_.work_time_s = seconds(SteadyClock::now() - period_start);
  }
  return result_;
}

void ControlPeriodSupervisor::runController(const PeriodInput& in,
                                            SteadyClock::time_point period_start,
                                            SteadyClock::time_point deadline) {
  fusion_.clear();
  for (int l = 0; l < kLidarCount; ++l) {
    const LidarInput& lidar = in.lidars[l];
    if (result_.decision.action == SafetyAction::kDegrade && l == result_.decision.lost_lidar) {
      continue;
    }
    // Checked in checkInputs with the same mount: a scan that reaches here is accepted.
    if (lidar.scan != nullptr && result_.rejection[l].empty()) {
      fusion_.addScan(*lidar.scan, lidar.mount);
    }
  }
  known_points_ = fusion_.obstacles();
  known_kinds_ = fusion_.obstacleKinds();
  const Input velocity = in.measured_velocity && in.measured_velocity->allFinite()
                             ? *in.measured_velocity
                             : history_[0];
  const bool steady = config_.timing == TimingMode::kSteady;
  bool late = false;
  const char* why_late = steady ? "the period's work ran past the deadline"
                                : "the injected solve latency ran past the deadline";

  if (cbmpc_) {
    if (injection_) {
      result_.injected_delay_s = injection_->nextDelay();
      // Wait it out on the walker's clock, but never past the deadline: the delay stands for a
      // solver that is slow, and a slow solver is stopped at the deadline.
      if (steady && result_.injected_delay_s > 0.0) {
        const auto until = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                    std::chrono::duration<double>(result_.injected_delay_s));
        std::this_thread::sleep_until(std::min(until, deadline));
      }
    }
    if (steady && SteadyClock::now() >= deadline) {
      late = true;  // no time left to solve at all
    } else {
      StepInput step;
      step.wrench = in.wrench;
      step.velocity = velocity;
      step.obstacles = known_points_;
      step.point_kinds = known_kinds_;
      step.applied_history = history_;
      if (steady) step.deadline = deadline;
      const StepResult& r = cbmpc_->step(step);
      result_.step = &r;
      result_.solve_time_s = r.solve_time_s;
      const double work = steady ? seconds(SteadyClock::now() - period_start)
                                 : result_.injected_delay_s;
      late = work > config_.supervisor.deadline_s;
      // The controller's own budget ran out: a missed deadline as well, with the same backup.
      if (!late && r.outcome == StepOutcome::kFallback && r.reason == FallbackReason::kTimeLimit) {
        late = true;
        why_late = "the solve ran out of solver.max_solve_time_s";
      } else if (!late) {
        if (r.outcome == StepOutcome::kFallback) {
          result_.outcome = PeriodOutcome::kControllerFallback;
          result_.message = std::string(iwander_cbmpc::toString(r.reason)) + ": " + r.message;
          ++counters_.controller_fallbacks;
          accepted_plan_.clear();
          applyBrake(Backup::kObstacleAwareBrake);
        } else {
          result_.outcome = r.outcome == StepOutcome::kSolved ? PeriodOutcome::kSolved
                                                              : PeriodOutcome::kSolvedWithSlack;
          result_.command = r.command;
          accepted_plan_ = r.plan;
          plan_age_ = 0;
          misses_in_a_row_ = 0;
        }
      }
    }
  } else {
    const auto started = SteadyClock::now();
    result_.command = baseline_->step(velocity, in.wrench, known_points_, config_.cbmpc.ocp.step_s);
    result_.solve_time_s = seconds(SteadyClock::now() - started);
    result_.outcome = PeriodOutcome::kAdmittance;
    late = steady && seconds(SteadyClock::now() - period_start) > config_.supervisor.deadline_s;
    if (!late) misses_in_a_row_ = 0;
  }
  if (late) applyBackup(why_late);

  if (result_.decision.action == SafetyAction::kDegrade && lost_lidar_guard_) {
    const Input braked =
        result_.backup == Backup::kObstacleAwareBrake
            ? result_.command
            : brake_.decide(known_points_, history_[0], history_[1]).command;
    const Input limited =
        lost_lidar_guard_->limit(result_.command, braked, result_.decision.lost_lidar);
    if (limited != result_.command) accepted_plan_.clear();  // no longer the plan in force
    result_.command = limited;
  }

  if (cbmpc_ && result_.backup != Backup::kObstacleAwareBrake) {
    fusion_.surfacePoints(surface_points_);
    result_.stoppable_fraction =
        stopping_guard_.stoppableFraction(surface_points_, velocity, result_.command);
    if (result_.stoppable_fraction < 1.0) {
      result_.command = result_.command.allFinite()
                            ? Input(result_.stoppable_fraction * result_.command)
                            : Input(Input::Zero());
      accepted_plan_.clear();  // no longer the plan in force
      ++counters_.stopping_guard_periods;
    }
  }
}

void ControlPeriodSupervisor::applyBackup(const char* why) {
  ++counters_.deadline_misses;
  ++misses_in_a_row_;
  result_.outcome = PeriodOutcome::kDeadlineMissed;
  result_.message = why;
  if (misses_in_a_row_ <= config_.supervisor.max_shifted_plan_periods && shiftedPlanIsSafe()) {
    result_.command = candidate_.front();
    result_.backup = Backup::kShiftedPlan;
    ++counters_.shifted_plan_periods;
    return;
  }
  accepted_plan_.clear();
  applyBrake(Backup::kObstacleAwareBrake);
}

bool ControlPeriodSupervisor::shiftedPlanIsSafe() {
  const int n = config_.cbmpc.ocp.horizon_steps;
  if (accepted_plan_.size() != static_cast<std::size_t>(n) || plan_age_ < 1 || plan_age_ >= n) {
    return false;
  }
  // The plan's inputs from this period on, then the gentle stop from its last one: N inputs
  // again, checked row by row against this period's points as a fresh plan would be.
  candidate_.assign(accepted_plan_.begin() + plan_age_, accepted_plan_.end());
  Input u1 = candidate_.back();
  Input u2 = candidate_.size() >= 2 ? candidate_[candidate_.size() - 2] : history_[0];
  while (static_cast<int>(candidate_.size()) < n) {
    const Input u = brakingCommand(config_.cbmpc.braking, u1, u2, config_.cbmpc.ocp.step_s);
    candidate_.push_back(u);
    u2 = u1;
    u1 = u;
  }
  check_data_.obstacles = known_points_;
  check_data_.point_kinds = known_kinds_;
  check_data_.barrier_floor.resize(known_points_.size());
  const FootprintCbf& cbf = model_.cbf();
  for (std::size_t i = 0; i < known_points_.size(); ++i) {
    check_data_.barrier_floor[i] =
        restFloor(cbf, known_points_[i], config_.cbmpc.ocp, check_data_.kindOf(i));
  }
  check_data_.previous_input = history_[0];
  check_data_.previous_input2 = history_[1];
  model_.computeRollout(candidate_, rollout_);
  return model_.maxViolation(check_data_, candidate_, zero_slack_, rollout_) <=
         config_.cbmpc.solver.feasibility_tolerance;
}

void ControlPeriodSupervisor::applyBrake(Backup backup) {
  result_.brake = brake_.decide(known_points_, history_[0], history_[1]);
  result_.command = result_.brake.command;
  result_.backup = backup;
  ++counters_.obstacle_aware_brakes;
  if (!result_.brake.keeps_floor) ++counters_.brakes_below_floor;
}

void ControlPeriodSupervisor::finish() {
  // Belt and braces: whatever produced it, the motors get a finite command within the limits.
  const Input& limit = config_.cbmpc.ocp.input_limit;
  Input c = result_.command;
  for (int d = 0; d < 3; ++d) c[d] = std::isfinite(c[d]) ? std::clamp(c[d], -limit[d], limit[d]) : 0.0;
  if (c != result_.command) {
    ++counters_.commands_clamped;
    result_.command = c;
  }
  history_[1] = history_[0];
  history_[0] = result_.command;
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
