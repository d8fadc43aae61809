// C API over the core (cbmpc.h). Every entry point catches everything: no exception crosses.
#include "iwander_cbmpc/cbmpc.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "iwander_cbmpc/core/cbmpc_controller.h"

struct cbmpc_controller {
  explicit cbmpc_controller(const iwander_cbmpc::CbmpcSettings& settings)
      : core(settings), horizon(settings.ocp.horizon_steps) {
    const std::size_t max_points = static_cast<std::size_t>(settings.ocp.max_obstacles);
    input.obstacles.reserve(max_points);
    problem.obstacles.reserve(max_points);
    problem.reference.reserve(static_cast<std::size_t>(horizon) + 1);
    warm.reserve(horizon);
    last_error.reserve(512);
  }

  iwander_cbmpc::CbmpcController core;
  int horizon;
  bool has_result = false;
  iwander_cbmpc::StepInput input;
  iwander_cbmpc::OcpData problem;
  iwander_cbmpc::InputSequence warm;
  std::string last_error;
};

namespace {

using iwander_cbmpc::CbmpcSettings;

void copy3(const double* in, Eigen::Vector3d& out) { out = Eigen::Vector3d(in[0], in[1], in[2]); }
void copy3(const Eigen::Vector3d& in, double* out) {
  for (int d = 0; d < 3; ++d) out[d] = in[d];
}

CbmpcSettings toCore(const cbmpc_settings& s) {
  CbmpcSettings c;
  copy3(s.admittance_mass, c.admittance.mass);
  copy3(s.admittance_damping, c.admittance.damping);
  c.footprint.half_length = s.footprint_half_length;
  c.footprint.half_width = s.footprint_half_width;
  c.ocp.horizon_steps = s.horizon_steps;
  c.ocp.step_s = s.step_time;
  copy3(s.weight_tracking, c.ocp.weight_tracking);
  copy3(s.weight_effort, c.ocp.weight_effort);
  copy3(s.weight_jerk, c.ocp.weight_jerk);
  c.ocp.cbf_rate = s.cbf_rate;
  copy3(s.input_limit, c.ocp.input_limit);
  c.ocp.slack_weight_linear = s.slack_weight_linear;
  c.ocp.slack_weight_quadratic = s.slack_weight_quadratic;
  c.ocp.max_obstacles = s.max_obstacles;
  c.ocp.safety_margin = s.safety_margin;
  // An out-of-range code stays out of range, for validate() to name.
  c.ocp.row_face = static_cast<iwander_cbmpc::RowFace>(s.row_face);
  c.ocp.corner_face_margin = s.corner_face_margin;
  c.solver.inner_constraint_tolerance = s.inner_constraint_tolerance;
  c.solver.constraint_backoff = s.constraint_backoff;
  c.solver.feasibility_tolerance = s.feasibility_tolerance;
  c.solver.relative_cost_tolerance = s.relative_cost_tolerance;
  c.solver.max_inner_iterations = s.max_inner_iterations;
  c.solver.max_outer_iterations = s.max_outer_iterations;
  c.solver.max_solve_time_s = s.max_solve_time;
  c.solver.working_set_margin = s.working_set_margin;
  c.solver.bound_activation_ratio = s.bound_activation_ratio;
  copy3(s.braking_deceleration, c.braking.deceleration);
  copy3(s.braking_jerk, c.braking.jerk);
  return c;
}

// The core names each violation by its settings key; the C API gives each field its own code
// and names the C field in messages.
struct FieldEntry {
  const char* core_key;
  const char* c_field;
  cbmpc_status status;
};

const FieldEntry kFields[] = {
    {"admittance.mass", "admittance_mass", CBMPC_ERROR_INVALID_ADMITTANCE_MASS},
    {"admittance.damping", "admittance_damping", CBMPC_ERROR_INVALID_ADMITTANCE_DAMPING},
    {"footprint.half_length", "footprint_half_length", CBMPC_ERROR_INVALID_FOOTPRINT_HALF_LENGTH},
    {"footprint.half_width", "footprint_half_width", CBMPC_ERROR_INVALID_FOOTPRINT_HALF_WIDTH},
    {"ocp.horizon_steps", "horizon_steps", CBMPC_ERROR_INVALID_HORIZON_STEPS},
    {"ocp.step_s", "step_time", CBMPC_ERROR_INVALID_STEP_TIME},
    {"ocp.weight_tracking", "weight_tracking", CBMPC_ERROR_INVALID_WEIGHT_TRACKING},
    {"ocp.weight_effort", "weight_effort", CBMPC_ERROR_INVALID_WEIGHT_EFFORT},
    {"ocp.weight_jerk", "weight_jerk", CBMPC_ERROR_INVALID_WEIGHT_JERK},
    {"ocp.cbf_rate", "cbf_rate", CBMPC_ERROR_INVALID_CBF_RATE},
    {"ocp.input_limit", "input_limit", CBMPC_ERROR_INVALID_INPUT_LIMIT},
    {"ocp.slack_weight_linear", "slack_weight_linear", CBMPC_ERROR_INVALID_SLACK_WEIGHT_LINEAR},
    {"ocp.slack_weight_quadratic", "slack_weight_quadratic",
     CBMPC_ERROR_INVALID_SLACK_WEIGHT_QUADRATIC},
    {"ocp.max_obstacles", "max_obstacles", CBMPC_ERROR_INVALID_MAX_OBSTACLES},
    {"ocp.safety_margin", "safety_margin", CBMPC_ERROR_INVALID_SAFETY_MARGIN},
    {"ocp.row_face", "row_face", CBMPC_ERROR_INVALID_ROW_FACE},
    {"ocp.corner_face_margin", "corner_face_margin", CBMPC_ERROR_INVALID_CORNER_FACE_MARGIN},
    {"solver.inner_constraint_tolerance", "inner_constraint_tolerance",
     CBMPC_ERROR_INVALID_INNER_CONSTRAINT_TOLERANCE},
    {"solver.constraint_backoff", "constraint_backoff", CBMPC_ERROR_INVALID_CONSTRAINT_BACKOFF},
    {"solver.feasibility_tolerance", "feasibility_tolerance",
     CBMPC_ERROR_INVALID_FEASIBILITY_TOLERANCE},
    {"solver.relative_cost_tolerance", "relative_cost_tolerance",
     CBMPC_ERROR_INVALID_RELATIVE_COST_TOLERANCE},
    {"solver.max_inner_iterations", "max_inner_iterations",
     CBMPC_ERROR_INVALID_MAX_INNER_ITERATIONS},
    {"solver.max_outer_iterations", "max_outer_iterations",
     CBMPC_ERROR_INVALID_MAX_OUTER_ITERATIONS},
    {"solver.max_solve_time_s", "max_solve_time", CBMPC_ERROR_INVALID_MAX_SOLVE_TIME},
    {"solver.working_set_margin", "working_set_margin", CBMPC_ERROR_INVALID_WORKING_SET_MARGIN},
    {"solver.bound_activation_ratio", "bound_activation_ratio",
     CBMPC_ERROR_INVALID_BOUND_ACTIVATION_RATIO},
    {"braking.deceleration", "braking_deceleration", CBMPC_ERROR_INVALID_BRAKING_DECELERATION},
    {"braking.jerk", "braking_jerk", CBMPC_ERROR_INVALID_BRAKING_JERK},
};

const FieldEntry* fieldForKey(const std::string& key) {
  for (const FieldEntry& e : kFields) {
    const std::size_t len = std::strlen(e.core_key);
    if (key.compare(0, len, e.core_key) == 0 && (key.size() == len || key[len] == '[')) {
      return &e;
    }
  }
  return nullptr;
}

void writeMessage(const std::string& text, char* message, std::size_t size) {
  if (message == nullptr || size == 0) return;
  const std::size_t n = std::min(text.size(), size - 1);
  std::memcpy(message, text.data(), n);
  message[n] = '\0';
}

// "step_time (ocp.step_s) is nan, must be finite and > 0 [s]; ..." and the first field's code.
cbmpc_status validateInto(const cbmpc_settings& settings, std::string& text) {
  const auto violations = toCore(settings).validate();
  text.clear();
  if (violations.empty()) return CBMPC_OK;
  for (const auto& v : violations) {
    const FieldEntry* field = fieldForKey(v.key);
    if (!text.empty()) text += "; ";
    if (field) text += std::string(field->c_field) + v.key.substr(std::strlen(field->core_key));
    text += " (" + v.key + "): " + v.message;
  }
  const FieldEntry* first = fieldForKey(violations.front().key);
  return first ? first->status : CBMPC_ERROR_INTERNAL;
}

// Formats into the handle's reserved last_error: no allocation on the error path of a step.
cbmpc_status fail(cbmpc_controller* c, cbmpc_status status, const char* format, ...)
    __attribute__((format(printf, 3, 4)));
cbmpc_status fail(cbmpc_controller* c, cbmpc_status status, const char* format, ...) {
  if (c) {
    char buffer[512];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    c->last_error.assign(buffer);
  }
  return status;
}

bool allFinite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// Copies borrowed points into the preallocated list; the caller checked the count.
void copyPoints(const double* points, std::size_t n, iwander_cbmpc::PointList& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = iwander_cbmpc::Point2(points[2 * i], points[2 * i + 1]);
}

template <typename F>
cbmpc_status guarded(cbmpc_controller* c, F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(c, CBMPC_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(c, CBMPC_ERROR_INTERNAL, "internal error: %s", e.what());
  } catch (...) {
    return fail(c, CBMPC_ERROR_INTERNAL, "internal error");
  }
}

template <typename F>
cbmpc_status withResult(const cbmpc_controller* c, F&& body) {
  if (c == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  if (!c->has_result) return CBMPC_ERROR_NO_RESULT;
  try {
    return body(c->core.lastResult());
  } catch (...) {
    return CBMPC_ERROR_INTERNAL;
  }
}

cbmpc_status copyStates(const iwander_cbmpc::StateTrajectory& states, double* out,
                        std::size_t length) {
  if (out == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  if (length < 3 * states.size()) return CBMPC_ERROR_BUFFER_TOO_SMALL;
  for (std::size_t k = 0; k < states.size(); ++k) copy3(states[k], out + 3 * k);
  return CBMPC_OK;
}

cbmpc_status mapOutcome(const iwander_cbmpc::StepResult& r) {
  return r.outcome == iwander_cbmpc::StepOutcome::kFallback &&
                 r.reason == iwander_cbmpc::FallbackReason::kInvalidInput
             ? CBMPC_ERROR_INVALID_INPUT
             : CBMPC_OK;
}

}  // namespace

extern "C" {

const char* cbmpc_version(void) { return CBMPC_VERSION_STRING; }

const char* cbmpc_status_string(cbmpc_status status) {
  switch (status) {
    case CBMPC_OK: return "ok";
    case CBMPC_ERROR_NULL_ARGUMENT: return "a required pointer was NULL";
    case CBMPC_ERROR_INVALID_INPUT: return "invalid input";
    case CBMPC_ERROR_TOO_MANY_POINTS: return "more obstacle points than max_obstacles";
    case CBMPC_ERROR_BUFFER_TOO_SMALL: return "output buffer too small";
    case CBMPC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case CBMPC_ERROR_INTERNAL: return "internal error";
    case CBMPC_ERROR_NO_RESULT: return "no step or solve has run yet";
    case CBMPC_ERROR_INVALID_ADMITTANCE_MASS: return "invalid admittance_mass";
    case CBMPC_ERROR_INVALID_ADMITTANCE_DAMPING: return "invalid admittance_damping";
    case CBMPC_ERROR_INVALID_FOOTPRINT_HALF_LENGTH: return "invalid footprint_half_length";
    case CBMPC_ERROR_INVALID_FOOTPRINT_HALF_WIDTH: return "invalid footprint_half_width";
    case CBMPC_ERROR_INVALID_HORIZON_STEPS: return "invalid horizon_steps";
    case CBMPC_ERROR_INVALID_STEP_TIME: return "invalid step_time";
    case CBMPC_ERROR_INVALID_WEIGHT_TRACKING: return "invalid weight_tracking";
    case CBMPC_ERROR_INVALID_WEIGHT_EFFORT: return "invalid weight_effort";
    case CBMPC_ERROR_INVALID_WEIGHT_JERK: return "invalid weight_jerk";
    case CBMPC_ERROR_INVALID_CBF_RATE: return "invalid cbf_rate";
    case CBMPC_ERROR_INVALID_INPUT_LIMIT: return "invalid input_limit";
    case CBMPC_ERROR_INVALID_SLACK_WEIGHT_LINEAR: return "invalid slack_weight_linear";
    case CBMPC_ERROR_INVALID_SLACK_WEIGHT_QUADRATIC: return "invalid slack_weight_quadratic";
    case CBMPC_ERROR_INVALID_MAX_OBSTACLES: return "invalid max_obstacles";
    case CBMPC_ERROR_INVALID_INNER_CONSTRAINT_TOLERANCE:
      return "invalid inner_constraint_tolerance";
    case CBMPC_ERROR_INVALID_FEASIBILITY_TOLERANCE: return "invalid feasibility_tolerance";
    case CBMPC_ERROR_INVALID_RELATIVE_COST_TOLERANCE: return "invalid relative_cost_tolerance";
    case CBMPC_ERROR_INVALID_MAX_INNER_ITERATIONS: return "invalid max_inner_iterations";
    case CBMPC_ERROR_INVALID_MAX_OUTER_ITERATIONS: return "invalid max_outer_iterations";
    case CBMPC_ERROR_INVALID_MAX_SOLVE_TIME: return "invalid max_solve_time";
    case CBMPC_ERROR_INVALID_WORKING_SET_MARGIN: return "invalid working_set_margin";
    case CBMPC_ERROR_INVALID_BOUND_ACTIVATION_RATIO: return "invalid bound_activation_ratio";
    case CBMPC_ERROR_INVALID_BRAKING_DECELERATION: return "invalid braking_deceleration";
    case CBMPC_ERROR_INVALID_BRAKING_JERK: return "invalid braking_jerk";
    case CBMPC_ERROR_INVALID_CONSTRAINT_BACKOFF: return "invalid constraint_backoff";
    case CBMPC_ERROR_INVALID_SAFETY_MARGIN: return "invalid safety_margin";
    case CBMPC_ERROR_INVALID_ROW_FACE: return "invalid row_face";
    case CBMPC_ERROR_INVALID_CORNER_FACE_MARGIN: return "invalid corner_face_margin";
  }
  return "unknown status";
}

const char* cbmpc_outcome_string(cbmpc_outcome outcome) {
  switch (outcome) {
    case CBMPC_OUTCOME_SOLVED: return "solved";
    case CBMPC_OUTCOME_SOLVED_WITH_SLACK: return "solved with slack";
    case CBMPC_OUTCOME_FALLBACK: return "fallback";
  }
  return "unknown outcome";
}

const char* cbmpc_fallback_reason_string(cbmpc_fallback_reason reason) {
  switch (reason) {
    case CBMPC_FALLBACK_NONE: return "none";
    case CBMPC_FALLBACK_INVALID_INPUT: return "invalid input";
    case CBMPC_FALLBACK_SOLVER_FAILURE: return "solver failure";
    case CBMPC_FALLBACK_TIME_LIMIT: return "time limit";
    case CBMPC_FALLBACK_NON_FINITE: return "non-finite solver output";
    case CBMPC_FALLBACK_RECHECK_FAILED: return "plan failed the exact re-check";
  }
  return "unknown reason";
}

cbmpc_status cbmpc_default_settings(cbmpc_settings* s) {
  if (s == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  const CbmpcSettings c;  // the core's in-class defaults are the one source of truth
  copy3(c.admittance.mass, s->admittance_mass);
  copy3(c.admittance.damping, s->admittance_damping);
  s->footprint_half_length = c.footprint.half_length;
  s->footprint_half_width = c.footprint.half_width;
  s->horizon_steps = c.ocp.horizon_steps;
  s->step_time = c.ocp.step_s;
  copy3(c.ocp.weight_tracking, s->weight_tracking);
  copy3(c.ocp.weight_effort, s->weight_effort);
  copy3(c.ocp.weight_jerk, s->weight_jerk);
  s->cbf_rate = c.ocp.cbf_rate;
  copy3(c.ocp.input_limit, s->input_limit);
  s->slack_weight_linear = c.ocp.slack_weight_linear;
  s->slack_weight_quadratic = c.ocp.slack_weight_quadratic;
  s->max_obstacles = c.ocp.max_obstacles;
  s->safety_margin = c.ocp.safety_margin;
  s->row_face = static_cast<int>(c.ocp.row_face);
  s->corner_face_margin = c.ocp.corner_face_margin;
  s->inner_constraint_tolerance = c.solver.inner_constraint_tolerance;
  s->constraint_backoff = c.solver.constraint_backoff;
  s->feasibility_tolerance = c.solver.feasibility_tolerance;
  s->relative_cost_tolerance = c.solver.relative_cost_tolerance;
  s->max_inner_iterations = c.solver.max_inner_iterations;
  s->max_outer_iterations = c.solver.max_outer_iterations;
  s->max_solve_time = c.solver.max_solve_time_s;
  s->working_set_margin = c.solver.working_set_margin;
  s->bound_activation_ratio = c.solver.bound_activation_ratio;
  copy3(c.braking.deceleration, s->braking_deceleration);
  copy3(c.braking.jerk, s->braking_jerk);
  return CBMPC_OK;
}

cbmpc_status cbmpc_validate_settings(const cbmpc_settings* settings, char* message,
                                     size_t message_size) {
  if (settings == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  try {
    std::string text;
    const cbmpc_status status = validateInto(*settings, text);
    writeMessage(text, message, message_size);
    return status;
  } catch (...) {
    writeMessage("internal error", message, message_size);
    return CBMPC_ERROR_INTERNAL;
  }
}

cbmpc_status cbmpc_create(const cbmpc_settings* settings, cbmpc_controller** out, char* message,
                          size_t message_size) {
  if (out == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  *out = nullptr;
  if (settings == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  try {
    std::string text;
    const cbmpc_status status = validateInto(*settings, text);
    writeMessage(text, message, message_size);
    if (status != CBMPC_OK) return status;
    *out = new cbmpc_controller(toCore(*settings));
    return CBMPC_OK;
  } catch (const std::bad_alloc&) {
    writeMessage("out of memory", message, message_size);
    return CBMPC_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    writeMessage(std::string("internal error: ") + e.what(), message, message_size);
    return CBMPC_ERROR_INTERNAL;
  } catch (...) {
    writeMessage("internal error", message, message_size);
    return CBMPC_ERROR_INTERNAL;
  }
}

void cbmpc_destroy(cbmpc_controller* controller) { delete controller; }

cbmpc_status cbmpc_reset(cbmpc_controller* c) {
  if (c == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  return guarded(c, [&] {
    c->core.reset();
    c->has_result = false;
    c->last_error.clear();
    return CBMPC_OK;
  });
}

cbmpc_status cbmpc_step(cbmpc_controller* c, const cbmpc_step_input* in) {
  if (c == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  return guarded(c, [&] {
    c->last_error.clear();
    iwander_cbmpc::StepInput& input = c->input;
    const std::size_t max_points = static_cast<std::size_t>(c->core.settings().ocp.max_obstacles);
    cbmpc_status status = CBMPC_OK;
    if (in == nullptr || (in->n_points > 0 && in->points == nullptr)) {
      status = CBMPC_ERROR_NULL_ARGUMENT;
    } else if (in->n_points > max_points) {
      status = CBMPC_ERROR_TOO_MANY_POINTS;
    }
    if (status != CBMPC_OK) {
      // Still command something safe: the braking profile, by feeding an invalid step.
      input.wrench.setConstant(std::numeric_limits<double>::quiet_NaN());
      input.obstacles.clear();
      c->core.step(input);
      c->has_result = true;
      if (status == CBMPC_ERROR_NULL_ARGUMENT) {
        return fail(c, status, "step input or its points is NULL; braking");
      }
      return fail(c, status, "%zu points, at most max_obstacles = %zu; braking", in->n_points,
                  max_points);
    }
    copy3(in->wrench, input.wrench);
    copy3(in->velocity, input.velocity);
    copyPoints(in->points, in->n_points, input.obstacles);
    const auto& r = c->core.step(input);
    c->has_result = true;
    status = mapOutcome(r);
    return status == CBMPC_OK ? CBMPC_OK : fail(c, status, "%s; braking", r.message.c_str());
  });
}

cbmpc_status cbmpc_solve_problem(cbmpc_controller* c, const cbmpc_problem* p) {
  if (c == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  return guarded(c, [&] {
    c->last_error.clear();
    if (p == nullptr || p->reference == nullptr || (p->n_points > 0 && p->points == nullptr)) {
      return fail(c, CBMPC_ERROR_NULL_ARGUMENT, "problem, its reference or its points is NULL");
    }
    const std::size_t max_points = static_cast<std::size_t>(c->core.settings().ocp.max_obstacles);
    if (p->n_points > max_points) {
      return fail(c, CBMPC_ERROR_TOO_MANY_POINTS, "%zu points, at most max_obstacles = %zu",
                  p->n_points, max_points);
    }
    const int n = c->horizon;
    iwander_cbmpc::OcpData& data = c->problem;
    data.reference.resize(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) copy3(p->reference + 3 * k, data.reference[k]);
    copy3(p->previous_input, data.previous_input);
    copy3(p->previous_input2, data.previous_input2);
    copyPoints(p->points, p->n_points, data.obstacles);
    data.barrier_floor.clear();
    c->warm.resize(n);
    if (p->warm_start != nullptr) {
      if (!allFinite(p->warm_start, 3 * static_cast<std::size_t>(n))) {
        return fail(c, CBMPC_ERROR_INVALID_INPUT, "warm start is not finite");
      }
      for (int k = 0; k < n; ++k) copy3(p->warm_start + 3 * k, c->warm[k]);
    } else {
      for (auto& u : c->warm) u.setZero();
    }
    const auto& r = c->core.solve(data, c->warm);
    c->has_result = true;
    const cbmpc_status status = mapOutcome(r);
    return status == CBMPC_OK ? CBMPC_OK : fail(c, status, "%s", r.message.c_str());
  });
}

const char* cbmpc_step_message(const cbmpc_controller* c) {
  if (c == nullptr) return "controller is NULL";
  return c->has_result ? c->core.lastResult().message.c_str() : "";
}

const char* cbmpc_last_error(const cbmpc_controller* c) {
  return c == nullptr ? "controller is NULL" : c->last_error.c_str();
}

cbmpc_status cbmpc_get_step_info(const cbmpc_controller* c, cbmpc_step_info* info) {
  if (info == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    using iwander_cbmpc::FallbackReason;
    using iwander_cbmpc::StepOutcome;
    info->outcome = r.outcome == StepOutcome::kSolved            ? CBMPC_OUTCOME_SOLVED
                    : r.outcome == StepOutcome::kSolvedWithSlack ? CBMPC_OUTCOME_SOLVED_WITH_SLACK
                                                                 : CBMPC_OUTCOME_FALLBACK;
    switch (r.reason) {
      case FallbackReason::kNone: info->fallback_reason = CBMPC_FALLBACK_NONE; break;
      case FallbackReason::kInvalidInput: info->fallback_reason = CBMPC_FALLBACK_INVALID_INPUT; break;
      case FallbackReason::kSolverFailure: info->fallback_reason = CBMPC_FALLBACK_SOLVER_FAILURE; break;
      case FallbackReason::kTimeLimit: info->fallback_reason = CBMPC_FALLBACK_TIME_LIMIT; break;
      case FallbackReason::kNonFinite: info->fallback_reason = CBMPC_FALLBACK_NON_FINITE; break;
      case FallbackReason::kRecheckFailed: info->fallback_reason = CBMPC_FALLBACK_RECHECK_FAILED; break;
    }
    copy3(r.command, info->command);
    info->min_clearance = r.min_clearance;
    info->min_predicted_barrier = r.min_predicted_barrier;
    info->max_slack = r.max_slack;
    info->intrusions = r.intrusions;
    info->max_violation = r.max_violation;
    info->cost = r.cost;
    info->max_multiplier_sum = 0.0;
    info->iterations = r.iterations;
    info->inner_solves = r.inner_solves;
    info->working_rows = r.working_rows;
    info->solve_time = r.solve_time_s;
    info->horizon_steps = c->horizon;
    info->n_points = static_cast<size_t>(r.point_count);
    return CBMPC_OK;
  });
}

cbmpc_status cbmpc_get_command(const cbmpc_controller* c, double* command) {
  if (command == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    copy3(r.command, command);
    return CBMPC_OK;
  });
}

cbmpc_status cbmpc_get_plan(const cbmpc_controller* c, double* inputs, size_t length) {
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    return copyStates(r.plan, inputs, length);
  });
}

cbmpc_status cbmpc_get_predicted_states(const cbmpc_controller* c, double* states, size_t length) {
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    return copyStates(r.predicted, states, length);
  });
}

cbmpc_status cbmpc_get_reference(const cbmpc_controller* c, double* states, size_t length) {
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    return copyStates(r.reference, states, length);
  });
}

cbmpc_status cbmpc_get_slack(const cbmpc_controller* c, double* slack, size_t length) {
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    if (slack == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
    if (length < r.slack.size()) return CBMPC_ERROR_BUFFER_TOO_SMALL;
    std::copy(r.slack.begin(), r.slack.end(), slack);
    return CBMPC_OK;
  });
}

cbmpc_status cbmpc_get_active_faces(const cbmpc_controller* c, int* faces, size_t length) {
  return withResult(c, [&](const iwander_cbmpc::StepResult& r) {
    if (faces == nullptr && !r.active_faces.empty()) return CBMPC_ERROR_NULL_ARGUMENT;
    if (length < r.active_faces.size()) return CBMPC_ERROR_BUFFER_TOO_SMALL;
    std::copy(r.active_faces.begin(), r.active_faces.end(), faces);
    return CBMPC_OK;
  });
}

}  // extern "C"
