// C API over the core (cbmpc.h). Every entry point catches everything: no exception crosses.
#include "iwander_cbmpc/cbmpc.h"

#include <algorithm>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/settings_fields.h"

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

// The C struct's members by core settings key. Their types follow the core's field table
// (settings_fields.h): a real is a double, a triple three doubles, an integer or a choice an int
// (the C enums are int-sized). test_capi_contract checks that every row of the table has its
// member here and that every member of the struct is reached.
struct CField {
  const char* core_key;
  const char* c_name;
  std::size_t offset;
};

#define IWANDER_C_FIELD(key, member) CField{key, #member, offsetof(cbmpc_settings, member)}
const CField kCFields[] = {
    IWANDER_C_FIELD("admittance.mass", admittance_mass),
    IWANDER_C_FIELD("admittance.damping", admittance_damping),
    IWANDER_C_FIELD("footprint.half_length", footprint_half_length),
    IWANDER_C_FIELD("footprint.half_width", footprint_half_width),
    IWANDER_C_FIELD("ocp.horizon_steps", horizon_steps),
    IWANDER_C_FIELD("ocp.step_s", step_time),
    IWANDER_C_FIELD("ocp.weight_tracking", weight_tracking),
    IWANDER_C_FIELD("ocp.weight_effort", weight_effort),
    IWANDER_C_FIELD("ocp.weight_jerk", weight_jerk),
    IWANDER_C_FIELD("ocp.cbf_rate", cbf_rate),
    IWANDER_C_FIELD("ocp.input_limit", input_limit),
    IWANDER_C_FIELD("ocp.slack_weight_linear", slack_weight_linear),
    IWANDER_C_FIELD("ocp.slack_weight_quadratic", slack_weight_quadratic),
    IWANDER_C_FIELD("ocp.max_obstacles", max_obstacles),
    IWANDER_C_FIELD("ocp.safety_margin", safety_margin),
    IWANDER_C_FIELD("ocp.row_face", row_face),
    IWANDER_C_FIELD("ocp.corner_face_margin", corner_face_margin),
    IWANDER_C_FIELD("ocp.near_end_beam_angle", near_end_beam_angle),
    IWANDER_C_FIELD("ocp.effort_term", effort_term),
    IWANDER_C_FIELD("ocp.jerk_term", jerk_term),
    IWANDER_C_FIELD("ocp.yaw_band", yaw_band),
    IWANDER_C_FIELD("solver.inner_constraint_tolerance", inner_constraint_tolerance),
    IWANDER_C_FIELD("solver.constraint_backoff", constraint_backoff),
    IWANDER_C_FIELD("solver.feasibility_tolerance", feasibility_tolerance),
    IWANDER_C_FIELD("solver.relative_cost_tolerance", relative_cost_tolerance),
    IWANDER_C_FIELD("solver.max_inner_iterations", max_inner_iterations),
    IWANDER_C_FIELD("solver.max_outer_iterations", max_outer_iterations),
    IWANDER_C_FIELD("solver.max_solve_time_s", max_solve_time),
    IWANDER_C_FIELD("solver.working_set_margin", working_set_margin),
    IWANDER_C_FIELD("solver.bound_activation_ratio", bound_activation_ratio),
    IWANDER_C_FIELD("braking.deceleration", braking_deceleration),
    IWANDER_C_FIELD("braking.jerk", braking_jerk),
};
#undef IWANDER_C_FIELD
static_assert(sizeof(cbmpc_row_face) == sizeof(int) && sizeof(cbmpc_input_penalty) == sizeof(int),
              "the C enums are stored as int");

// Each C member with its core row; throws if the two tables disagree (a bug, reported as
// CBMPC_ERROR_INTERNAL by the callers).
struct BoundField {
  const CField* c;
  const iwander_cbmpc::SettingsField<CbmpcSettings>* core;
};
const std::vector<BoundField>& boundFields() {
  static const std::vector<BoundField> bound = [] {
    std::vector<BoundField> out;
    for (const CField& f : kCFields) {
      const auto* row = iwander_cbmpc::findCbmpcSettingsField(f.core_key);
      if (row == nullptr) throw std::logic_error(std::string("no core setting ") + f.core_key);
      out.push_back({&f, row});
    }
    if (out.size() != iwander_cbmpc::cbmpcSettingsFields().size()) {
      throw std::logic_error("the C settings struct lacks a core setting");
    }
    return out;
  }();
  return bound;
}

bool isIntegral(const iwander_cbmpc::FieldSpec& spec) {
  return spec.type != iwander_cbmpc::FieldType::kReal;
}

CbmpcSettings toCore(const cbmpc_settings& s) {
  CbmpcSettings c;
  const auto* base = reinterpret_cast<const unsigned char*>(&s);
  for (const BoundField& f : boundFields()) {
    for (int i = 0; i < f.core->spec.size; ++i) {
      double value = 0.0;
      if (isIntegral(f.core->spec)) {
        int v = 0;
        std::memcpy(&v, base + f.c->offset + i * sizeof(int), sizeof v);
        value = v;  // an out-of-range value stays out of range, for validate() to name
      } else {
        std::memcpy(&value, base + f.c->offset + i * sizeof(double), sizeof value);
      }
      f.core->set(c, i, value);
    }
  }
  return c;
}

void fromCore(const CbmpcSettings& c, cbmpc_settings& s) {
  auto* base = reinterpret_cast<unsigned char*>(&s);
  for (const BoundField& f : boundFields()) {
    for (int i = 0; i < f.core->spec.size; ++i) {
      const double value = f.core->get(c, i);
      if (isIntegral(f.core->spec)) {
        const int v = static_cast<int>(value);
        std::memcpy(base + f.c->offset + i * sizeof(int), &v, sizeof v);
      } else {
        std::memcpy(base + f.c->offset + i * sizeof(double), &value, sizeof value);
      }
    }
  }
}

// The C member named by a core key ("ocp.weight_jerk[2]" names weight_jerk).
const CField* fieldForKey(const std::string& key) {
  for (const CField& e : kCFields) {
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

// "step_time (ocp.step_s): is nan, must be finite and > 0 [s]; ..." for every invalid field.
cbmpc_status validateInto(const cbmpc_settings& settings, std::string& text) {
  text.clear();
  if (settings.struct_size != sizeof(cbmpc_settings)) {
    text = "settings.struct_size is " + std::to_string(settings.struct_size) + ", this library (" +
           CBMPC_VERSION_STRING + ") has " + std::to_string(sizeof(cbmpc_settings)) +
           ": a program built against another cbmpc.h, or settings not filled by "
           "cbmpc_default_settings()";
    return CBMPC_ERROR_ABI_MISMATCH;
  }
  const auto violations = toCore(settings).validate();
  if (violations.empty()) return CBMPC_OK;
  for (const auto& v : violations) {
    const CField* field = fieldForKey(v.key);
    if (!text.empty()) text += "; ";
    if (field) text += std::string(field->c_name) + v.key.substr(std::strlen(field->core_key));
    text += " (" + v.key + "): " + v.message;
  }
  return CBMPC_ERROR_INVALID_SETTING;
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
    case CBMPC_ERROR_ABI_MISMATCH: return "settings of another ABI (struct_size)";
    case CBMPC_ERROR_INVALID_SETTING: return "a setting is outside its range";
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

cbmpc_status cbmpc_default_settings(cbmpc_settings* s, size_t struct_size) {
  if (s == nullptr) return CBMPC_ERROR_NULL_ARGUMENT;
  if (struct_size != sizeof(cbmpc_settings)) return CBMPC_ERROR_ABI_MISMATCH;
  try {
    s->struct_size = struct_size;
    fromCore(CbmpcSettings{}, *s);  // the core's in-class defaults are the one source of truth
    return CBMPC_OK;
  } catch (...) {
    return CBMPC_ERROR_INTERNAL;
  }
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
