#include "iwander_cbmpc/core/cbmpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/core/braking.h"

namespace iwander_cbmpc {

const char* toString(StepOutcome outcome) {
  switch (outcome) {
    case StepOutcome::kSolved: return "solved";
    case StepOutcome::kSolvedWithSlack: return "solved with slack";
    case StepOutcome::kFallback: return "fallback";
  }
  return "unknown";
}

const char* toString(FallbackReason reason) {
  switch (reason) {
    case FallbackReason::kNone: return "none";
    case FallbackReason::kInvalidInput: return "invalid input";
    case FallbackReason::kSolverFailure: return "solver failure";
    case FallbackReason::kTimeLimit: return "time limit";
    case FallbackReason::kNonFinite: return "non-finite solver output";
    case FallbackReason::kRecheckFailed: return "plan failed the exact re-check";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

const CbmpcSettings& requireValid(const CbmpcSettings& settings) {
  const auto violations = settings.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid CB-MPC settings: " + describe(violations));
  }
  return settings;
}

// A slack below this is numerical noise of the slack formulation, not a relaxed row [m/s].
constexpr double kSlackInUse = 1e-9;

}  // namespace

CbmpcController::CbmpcController(const CbmpcSettings& settings, std::unique_ptr<OcpSolver> solver)
    : settings_(requireValid(settings)),
      model_(settings_.ocp, settings_.footprint),
      solver_(solver ? std::move(solver)
                     : makeSlsqpSolver(model_, settings_.solver, settings_.ocp.max_obstacles)) {
  const int n = settings_.ocp.horizon_steps;
  const std::size_t max_points = static_cast<std::size_t>(settings_.ocp.max_obstacles);
  data_.reference.reserve(n + 1);
  data_.reference_inputs.reserve(n);
  data_.yaw_rate_reference.reserve(n);
  reference_velocities_.reserve(n);
  data_.obstacles.reserve(max_points);
  data_.barrier_floor.reserve(max_points);
  data_.point_kinds.reserve(max_points);
  warm_.assign(n, Input::Zero());
  zero_warm_.assign(n, Input::Zero());
  result_.message.reserve(sizeof message_buffer_);
  solution_.message.reserve(sizeof message_buffer_);
  result_.plan.reserve(n);
  result_.predicted.reserve(n + 1);
  result_.reference.reserve(n + 1);
  result_.slack.reserve(n);
  result_.active_faces.reserve(n * max_points);
  solution_.inputs.reserve(n);
  solution_.slack.reserve(n);
  // Size the rollout buffers once, here, rather than on the first step.
  model_.computeRollout(zero_warm_, solution_.rollout);
}

void CbmpcController::setMessage(const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(message_buffer_, sizeof message_buffer_, format, args);
  va_end(args);
  result_.message.assign(message_buffer_);  // fits the reserved capacity: no allocation
}

void CbmpcController::reset() {
  previous_input_.setZero();
  previous_input2_.setZero();
  std::fill(warm_.begin(), warm_.end(), Input::Zero());
  model_yaw_rate_valid_ = false;
  // Field by field, so that the reserved buffers keep their capacity.
  result_.command.setZero();
  result_.outcome = StepOutcome::kFallback;
  result_.reason = FallbackReason::kNone;
  result_.message.clear();
  result_.plan.clear();
  result_.predicted.clear();
  result_.reference.clear();
  result_.slack.clear();
  result_.active_faces.clear();
  result_.point_count = 0;
}

void CbmpcController::recordAppliedCommand(const Input& applied) {
  previous_input2_ = previous_input_;
  previous_input_ = applied.allFinite() ? applied : Input::Zero();
  std::fill(warm_.begin(), warm_.end(), Input::Zero());
  model_yaw_rate_valid_ = false;
}

void CbmpcController::replaceLastCommand(const Input& applied) {
  previous_input_ = applied.allFinite() ? applied : Input::Zero();
  std::fill(warm_.begin(), warm_.end(), Input::Zero());
  model_yaw_rate_valid_ = false;
}

bool CbmpcController::yawFollowsModel(const Input& measured) const {
  // The reference starts from the measured velocity so that it cannot wind up behind an
  // obstacle that holds the walker (admittance_reference.h). Where nothing holds the yaw, that
  // start lets the plan postpone the user's turn for ever: at rest the first step's yaw rate is
  // only T tau / M (a few mrad/s), a plan short of forward progress gives it up for a little
  // more, and next period the reference starts from the same zero (the walker crept skewed
  // into corridor gaps and froze there with the user turning it). So the yaw starts from the
  // model's own state, one period on from the last reference, when (a) the last command was
  // this controller's and reached the motors unchanged, (b) the base turned as commanded, and
  // (c) turning at the model's rate alone is admissible now: every point's CBF row holds on a
  // face that may hold it. Otherwise, and in translation always, the start is measured.
  // Only with the deviation effort term, whose walker is its model where free: the literal
  // term's walker lags its model everywhere by design (docs/transparency.md), and the paper's
  // reading of it, a reference from the current velocity, is kept as it is.
  if (settings_.ocp.effort_term != InputPenalty::kReferenceDeviation) return false;
  if (!model_yaw_rate_valid_ || !std::isfinite(model_yaw_rate_)) return false;
  if (!(std::abs(measured.z() - previous_input_.z()) <= kYawFollowTolerance)) return false;
  const Input turn(0.0, 0.0, model_yaw_rate_);
  const FootprintCbf& cbf = model_.cbf();
  const double gamma = settings_.ocp.cbf_rate;
  for (std::size_t i = 0; i < data_.obstacles.size(); ++i) {
    const Point2& p = data_.obstacles[i];
    const double floor = data_.barrier_floor[i];
    const int face = cbf.rowFace(State::Zero(), turn, p, gamma, floor, settings_.ocp.row_face,
                                 settings_.ocp.corner_face_margin,
                                 eitherFaceHolds(cbf, p, settings_.ocp, data_.kindOf(i)));
    if (!(cbf.row(State::Zero(), turn, p, face, gamma, floor) >= 0.0)) return false;
  }
  return true;
}

bool CbmpcController::invalidObstacles(const PointList& points) {
  if (static_cast<int>(points.size()) > settings_.ocp.max_obstacles) {
    setMessage("%zu obstacle points, at most ocp.max_obstacles = %d", points.size(),
               settings_.ocp.max_obstacles);
    return true;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      setMessage("obstacle point %zu is not finite", i);
      return true;
    }
  }
  return false;
}

bool CbmpcController::invalidPointKinds(const PointKinds& kinds) {
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    if (static_cast<int>(kinds[i]) > static_cast<int>(PointKind::kSideSurface)) {
      setMessage("point kind %d of obstacle %zu is none of sample, near end, side surface",
                 static_cast<int>(kinds[i]), i);
      return true;
    }
  }
  return false;
}

const StepResult& CbmpcController::step(const StepInput& input) {
  const auto start = Clock::now();
  const int n = settings_.ocp.horizon_steps;
  if (input.applied_history) {
    const Input& u1 = (*input.applied_history)[0];
    const Input& u2 = (*input.applied_history)[1];
    // The warm start is this controller's own plan shifted: it assumed its command was applied.
    if (!(u1 == previous_input_)) {
      std::fill(warm_.begin(), warm_.end(), Input::Zero());
      model_yaw_rate_valid_ = false;
    }
    previous_input_ = u1.allFinite() ? u1 : Input::Zero();
    previous_input2_ = u2.allFinite() ? u2 : Input::Zero();
  }
  solver_->setDeadline(input.deadline ? *input.deadline : SteadyClock::time_point::max());
  bool invalid = true;
  if (!input.wrench.allFinite()) setMessage("wrench is not finite");
  else if (!input.velocity.allFinite()) setMessage("measured velocity is not finite");
  else invalid = invalidObstacles(input.obstacles);
  if (!invalid && !input.point_kinds.empty() &&
      input.point_kinds.size() != input.obstacles.size()) {
    setMessage("point_kinds must be empty or have one entry per obstacle");
    invalid = true;
  }
  if (!invalid) invalid = invalidPointKinds(input.point_kinds);

  if (invalid) {
    model_yaw_rate_valid_ = false;
    brakeOnInvalidInput(previous_input_, previous_input2_);
  } else {
    data_.obstacles = input.obstacles;
    data_.point_kinds = input.point_kinds;
    // Every point is kept at the safety margin; one already closer (or inside the footprint)
    // may not come closer (footprint_cbf.h, settings.h).
    data_.barrier_floor.resize(data_.obstacles.size());
    for (std::size_t i = 0; i < data_.obstacles.size(); ++i) {
      data_.barrier_floor[i] =
          restFloor(model_.cbf(), data_.obstacles[i], settings_.ocp, data_.kindOf(i));
    }
    Input start_velocity = input.velocity;
    if (yawFollowsModel(input.velocity)) {
      // No faster than the walker can turn: beyond the limit the model would wind up too.
      const double limit = settings_.ocp.input_limit.z();
      start_velocity.z() = std::clamp(model_yaw_rate_, -limit, limit);
    }
    admittanceReference(settings_.admittance, input.wrench, start_velocity, settings_.ocp.step_s,
                        n, data_.reference, &reference_velocities_);
    model_yaw_rate_ = reference_velocities_[0].z();
    model_yaw_rate_valid_ = true;
    data_.previous_input = previous_input_;
    data_.previous_input2 = previous_input2_;
    data_.row_face = settings_.ocp.row_face;
    data_.effort_term = settings_.ocp.effort_term;
    data_.jerk_term = settings_.ocp.jerk_term;
    if (data_.effort_term == InputPenalty::kReferenceDeviation ||
        data_.jerk_term == InputPenalty::kReferenceDeviation) {
      referenceInputs(reference_velocities_, settings_.ocp.step_s, data_.reference_inputs,
                      data_.reference);
    } else {
      data_.reference_inputs.clear();
    }
    data_.yaw_band = settings_.ocp.yaw_band;
    data_.yaw_rate_reference.resize(n);
    for (int k = 0; k < n; ++k) data_.yaw_rate_reference[k] = reference_velocities_[k].z();
    solveAndCheck(warm_, previous_input_, previous_input2_);
    if (result_.outcome != StepOutcome::kFallback && solution_.anchor_plan &&
        solution_.status == SolveStatus::kTimeLimit) {
      // Out of time, the last exactly feasible plan is at best a partial answer and at worst
      // the shifted plan of earlier steps: the user's intention of then. Replayed step after
      // step it kept the walker rolling for 2 s after the user let go. On the walker the safe
      // default is to slow down within the base's limits; solve() (the benchmark) keeps it.
      setMessage("time limit: braking instead of replaying the last feasible plan");
      brake(FallbackReason::kTimeLimit, previous_input_, previous_input2_);
    }
  }

  if (result_.outcome == StepOutcome::kFallback) {
    std::fill(warm_.begin(), warm_.end(), Input::Zero());
    model_yaw_rate_valid_ = false;
  } else {
    // The warm start of the next step: this plan shifted by one step, last input repeated.
    for (int k = 0; k + 1 < n; ++k) warm_[k] = result_.plan[k + 1];
    warm_[n - 1] = result_.plan[n - 1];
  }
  previous_input2_ = previous_input_;
  previous_input_ = result_.command;
  result_.solve_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result_;
}

const StepResult& CbmpcController::solve(const OcpData& data, const InputSequence& warm) {
  const auto start = Clock::now();
  const int n = settings_.ocp.horizon_steps;
  solver_->setDeadline(SteadyClock::time_point::max());
  data_ = data;
  // The braking profile of an invalid problem starts from the problem's own history; the
  // controller's history is never touched here.
  const Input u1 = data.previous_input.allFinite() ? data.previous_input : Input::Zero();
  const Input u2 = data.previous_input2.allFinite() ? data.previous_input2 : Input::Zero();
  bool invalid = invalidObstacles(data.obstacles);
  if (!invalid && static_cast<int>(data.reference.size()) != n + 1) {
    setMessage("reference has %zu poses, expected N + 1 = %d", data.reference.size(), n + 1);
    invalid = true;
  }
  if (!invalid && !data.barrier_floor.empty() &&
      data.barrier_floor.size() != data.obstacles.size()) {
    setMessage("barrier_floor must be empty or have one entry per obstacle");
    invalid = true;
  }
  if (!invalid && !data.point_kinds.empty() &&
      data.point_kinds.size() != data.obstacles.size()) {
    setMessage("point_kinds must be empty or have one entry per obstacle");
    invalid = true;
  }
  if (!invalid) invalid = invalidPointKinds(data.point_kinds);
  if (!invalid && !data.reference_inputs.empty() &&
      static_cast<int>(data.reference_inputs.size()) != n) {
    setMessage("reference_inputs must be empty or have N = %d inputs", n);
    invalid = true;
  }
  for (std::size_t k = 0; !invalid && k < data.reference_inputs.size(); ++k) {
    if (!data.reference_inputs[k].allFinite()) {
      setMessage("reference input %zu is not finite", k);
      invalid = true;
    }
  }
  if (!invalid && std::isnan(data.yaw_band)) {
    setMessage("yaw_band is NaN");
    invalid = true;
  }
  if (!invalid && data.yaw_band >= 0.0 &&
      static_cast<int>(data.yaw_rate_reference.size()) != n) {
    setMessage("yaw_band >= 0 needs N = %d yaw_rate_reference values", n);
    invalid = true;
  }
  for (std::size_t k = 0; !invalid && data.yaw_band >= 0.0 && k < data.yaw_rate_reference.size();
       ++k) {
    if (!std::isfinite(data.yaw_rate_reference[k])) {
      setMessage("yaw_rate_reference %zu is not finite", k);
      invalid = true;
    }
  }
  if (!invalid && !(data.previous_input.allFinite() && data.previous_input2.allFinite())) {
    setMessage("previous inputs are not finite");
    invalid = true;
  }
  for (std::size_t k = 0; !invalid && k < data.reference.size(); ++k) {
    if (!data.reference[k].allFinite()) {
      setMessage("reference pose %zu is not finite", k);
      invalid = true;
    }
  }
  if (!invalid && !warm.empty() && static_cast<int>(warm.size()) != n) {
    setMessage("warm start has %zu inputs, expected N = %d", warm.size(), n);
    invalid = true;
  }
  if (invalid) {
    brakeOnInvalidInput(u1, u2);
  } else {
    solveAndCheck(warm.empty() ? zero_warm_ : warm, u1, u2);
  }
  result_.solve_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result_;
}

void CbmpcController::solveAndCheck(const InputSequence& warm, const Input& u1,
                                    const Input& u2) {
  solver_->solve(data_, warm, solution_);

  result_.iterations = solution_.evaluations;
  result_.inner_solves = solution_.inner_solves;
  result_.working_rows = solution_.max_working_rows;

  const int n = settings_.ocp.horizon_steps;
  bool finite = static_cast<int>(solution_.inputs.size()) == n &&
                static_cast<int>(solution_.slack.size()) == n;
  for (std::size_t k = 0; finite && k < solution_.inputs.size(); ++k) {
    finite = solution_.inputs[k].allFinite() && std::isfinite(solution_.slack[k]);
  }
  if (!finite) {
    setMessage("solver returned non-finite or mis-sized numbers");
    brake(FallbackReason::kNonFinite, u1, u2);
    return;
  }
  // SLSQP's iterates can end a rounding step outside the box (1.0000000000000024 m/s against
  // a 1 m/s limit, found by the C API's property test): the plan is clamped onto its input
  // box before it is checked, so what is checked is what is commanded.
  for (int k = 0; k < static_cast<int>(solution_.inputs.size()); ++k) {
    Input lower;
    Input upper;
    model_.inputBounds(data_, k, lower, upper);
    solution_.inputs[k] = solution_.inputs[k].cwiseMax(lower).cwiseMin(upper);
  }
  // Never trust the solver's own verdict: roll out and check every exact row here.
  Rollout& rollout = solution_.rollout;
  model_.computeRollout(solution_.inputs, rollout);
  const double violation = model_.maxViolation(data_, solution_.inputs, solution_.slack, rollout);
  // Converged, or out of iterations/time with the last exactly feasible plan in hand.
  const bool settled = solution_.status == SolveStatus::kConverged || solution_.anchor_plan;
  if (!settled) {
    const auto reason = solution_.status == SolveStatus::kTimeLimit
                            ? FallbackReason::kTimeLimit
                            : FallbackReason::kSolverFailure;
    setMessage("%s: %s", toString(solution_.status), solution_.message.c_str());
    brake(reason, u1, u2);
    return;
  }
  if (!(violation <= settings_.solver.feasibility_tolerance)) {
    setMessage("plan violates a constraint by %.3g (tolerance %.3g)", violation,
               settings_.solver.feasibility_tolerance);
    brake(FallbackReason::kRecheckFailed, u1, u2);
    return;
  }

  result_.plan = solution_.inputs;
  result_.predicted = rollout.states;
  result_.slack = solution_.slack;
  result_.max_slack = *std::max_element(result_.slack.begin(), result_.slack.end());
  result_.command = result_.plan[0];
  result_.outcome =
      result_.max_slack > kSlackInUse ? StepOutcome::kSolvedWithSlack : StepOutcome::kSolved;
  result_.reason = FallbackReason::kNone;
  if (solution_.status != SolveStatus::kConverged) {
    setMessage("%s; last exactly feasible plan used", toString(solution_.status));
  } else {
    result_.message.clear();
  }
  result_.max_violation = violation;
  result_.cost = solution_.cost;
  fillGeometry();
}

void CbmpcController::brakeOnInvalidInput(const Input& previous, const Input& previous2) {
  // Nothing of the rejected input is kept: the result describes the braking profile alone.
  data_.obstacles.clear();
  data_.barrier_floor.clear();
  data_.point_kinds.clear();
  data_.reference.assign(settings_.ocp.horizon_steps + 1, State::Zero());
  brake(FallbackReason::kInvalidInput, previous, previous2);
}

void CbmpcController::brake(FallbackReason reason, const Input& previous_given,
                            const Input& previous2_given) {
  const int n = settings_.ocp.horizon_steps;
  // The profile starts from the history as the drive can have followed it: a caller's previous
  // command beyond the input limits (1e10 m/s through the C API) never moved the walker faster
  // than the limits, and braking from it would command what no drive may be sent.
  const Input& limit = settings_.ocp.input_limit;
  const Input previous = previous_given.cwiseMax(-limit).cwiseMin(limit);
  const Input previous2 = previous2_given.cwiseMax(-limit).cwiseMin(limit);
  result_.command = brakingCommand(settings_.braking, previous, previous2, settings_.ocp.step_s);
  result_.outcome = StepOutcome::kFallback;
  result_.reason = reason;  // result_.message was set by the caller
  // The braking profile continued over the horizon, for display and for the caller's checks.
  result_.plan.resize(n);
  Input u1 = previous;
  Input u2 = previous2;
  result_.plan[0] = result_.command;
  for (int k = 1; k < n; ++k) {
    u2 = u1;
    u1 = result_.plan[k - 1];
    result_.plan[k] = brakingCommand(settings_.braking, u1, u2, settings_.ocp.step_s);
  }
  solution_.inputs = result_.plan;
  model_.computeRollout(result_.plan, solution_.rollout);
  result_.predicted = solution_.rollout.states;
  result_.slack.assign(n, 0.0);
  result_.max_slack = 0.0;
  result_.max_violation = model_.maxViolation(data_, result_.plan, result_.slack,
                                              solution_.rollout);
  result_.cost = 0.0;
  fillGeometry();
}

void CbmpcController::fillGeometry() {
  const int n = settings_.ocp.horizon_steps;
  const FootprintCbf& cbf = model_.cbf();
  const std::size_t points = data_.obstacles.size();
  result_.reference = data_.reference;
  result_.point_count = static_cast<int>(points);
  result_.active_faces.resize(static_cast<std::size_t>(n) * points);
  result_.min_clearance = std::numeric_limits<double>::infinity();
  result_.min_predicted_barrier = std::numeric_limits<double>::infinity();
  result_.intrusions = 0;
  for (std::size_t i = 0; i < points; ++i) {
    const Point2& p = data_.obstacles[i];
    result_.min_clearance = std::min(result_.min_clearance, cbf.clearance(p));
    if (cbf.barrier(p) < 0.0) ++result_.intrusions;
    for (int k = 0; k < n; ++k) {
      const Point2 o = FootprintCbf::bodyFramePoint(result_.predicted[k], p);
      // The face the plan's row imposes; the largest face where there is no plan (braking).
      const bool planned = static_cast<std::size_t>(k) < result_.plan.size();
      result_.active_faces[static_cast<std::size_t>(k) * points + i] =
          planned ? cbf.rowFace(result_.predicted[k], result_.plan[k], p,
                                settings_.ocp.cbf_rate, data_.floorOf(i), data_.row_face,
                                settings_.ocp.corner_face_margin,
                                eitherFaceHolds(cbf, p, settings_.ocp, data_.kindOf(i)))
                  : cbf.activeFace(o);
      result_.min_predicted_barrier = std::min(result_.min_predicted_barrier, cbf.barrier(o));
    }
  }
}

}  // namespace iwander_cbmpc
