#include "iwander_cbmpc/core/settings_fields.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace iwander_cbmpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kQuarterTurn = std::atan(1.0);  // pi/4

#define IWANDER_SCALAR(member) IWANDER_FIELD_SCALAR(CbmpcSettings, member)
#define IWANDER_TRIPLE(member) IWANDER_FIELD_TRIPLE(CbmpcSettings, member)
#define IWANDER_ENUM(member) IWANDER_FIELD_ENUM(CbmpcSettings, member)

using Field = SettingsField<CbmpcSettings>;

std::vector<Field> makeTable() {
  const std::vector<const char*> row_faces = {toString(RowFace::kLargestValue),
                                              toString(RowFace::kLargestRow)};
  const std::vector<const char*> penalties = {toString(InputPenalty::kAbsolute),
                                              toString(InputPenalty::kReferenceDeviation)};
  return {
      {positiveField("admittance.mass", 3, "kg, kg, kg m^2", "M_adm", "Table II",
                "admittance model's mass (Eq. 1)"),
       IWANDER_TRIPLE(admittance.mass)},
      {positiveField("admittance.damping", 3, "N s/m, N s/m, N m s/rad", "D_adm", "Table II",
                "admittance model's damping (Eq. 1): the walker cruises at F / D"),
       IWANDER_TRIPLE(admittance.damping)},
      {positiveField("footprint.half_length", 1, "m", "a = L/2", "Sec. II",
                "footprint half length along body x"),
       IWANDER_SCALAR(footprint.half_length)},
      {positiveField("footprint.half_width", 1, "m", "b = W/2", "Sec. II",
                "footprint half width along body y"),
       IWANDER_SCALAR(footprint.half_width)},
      {integerField("ocp.horizon_steps", 2, 200, "steps", "N_c", "Table II", "prediction horizon"),
       IWANDER_SCALAR(ocp.horizon_steps)},
      {positiveField("ocp.step_s", 1, "s", "T", "Table II", "step of the horizon and control period"),
       IWANDER_SCALAR(ocp.step_s)},
      {positiveField("ocp.weight_tracking", 3, "", "Q", "Table II",
                "weight of the pose error to the admittance reference"),
       IWANDER_TRIPLE(ocp.weight_tracking)},
      {positiveField("ocp.weight_effort", 3, "", "R", "Table II",
                "weight of the effort term (see ocp.effort_term)"),
       IWANDER_TRIPLE(ocp.weight_effort)},
      {nonNegativeField("ocp.weight_jerk", 3, "", "K", "Table II",
                   "weight of the jerk term (see ocp.jerk_term)"),
       IWANDER_TRIPLE(ocp.weight_jerk)},
      {positiveField("ocp.cbf_rate", 1, "1/s", "gamma", "Table II",
                "CBF decay rate (typical 0.2 .. 1.5)"),
       IWANDER_SCALAR(ocp.cbf_rate)},
      {positiveField("ocp.input_limit", 3, "m/s, m/s, rad/s", "u_max", "not in paper",
                "drive limits |u|, as the solver benchmark's u_max"),
       IWANDER_TRIPLE(ocp.input_limit)},
      {nonNegativeField("ocp.slack_weight_linear", 1, "", "rho_1", "not in paper",
                   "linear slack penalty per step"),
       IWANDER_SCALAR(ocp.slack_weight_linear)},
      {positiveField("ocp.slack_weight_quadratic", 1, "", "rho_2", "not in paper",
                "quadratic slack penalty per step"),
       IWANDER_SCALAR(ocp.slack_weight_quadratic)},
      {integerField("ocp.max_obstacles", 0, 1000, "points", "N_obs", "Sec. II-A",
               "obstacle points entering the OCP"),
       IWANDER_SCALAR(ocp.max_obstacles)},
      {nonNegativeField("ocp.safety_margin", 1, "m", "-", "not in paper",
                   "distance step() keeps from every point: floor min(h_0, margin)"),
       IWANDER_SCALAR(ocp.safety_margin)},
      {choiceField("ocp.row_face", row_faces, "not in paper",
              "face a CBF row imposes beyond a footprint corner in step()"),
       IWANDER_ENUM(ocp.row_face)},
      {nonNegativeField("ocp.corner_face_margin", 1, "m", "-", "not in paper",
                   "with largest_row, the smaller face must separate by floor + this"),
       IWANDER_SCALAR(ocp.corner_face_margin)},
      {realField("ocp.near_end_beam_angle", 1, "rad", 0.0, false, kQuarterTurn, false, "-",
            "not in paper",
            "a too-close near end beyond a corner takes either face on a beam this far from both"),
       IWANDER_SCALAR(ocp.near_end_beam_angle)},
      {choiceField("ocp.effort_term", penalties, "Eq. 3 read two ways",
              "what R penalises in step(): u, or u - u_ref (transparent in free space)"),
       IWANDER_ENUM(ocp.effort_term)},
      {choiceField("ocp.jerk_term", penalties, "Eq. 3 read two ways",
              "what K penalises in step(): d2u/dt2, or that of u - u_ref"),
       IWANDER_ENUM(ocp.jerk_term)},
      {realField("ocp.yaw_band", 1, "rad/s", -kInf, true, kInf, true, "-", "not in paper",
            "planned yaw rates lie between 0 and the reference's, widened by this; < 0: off"),
       IWANDER_SCALAR(ocp.yaw_band)},
      {positiveField("solver.inner_constraint_tolerance", 1, "m/s", "-", "not in paper",
                "NLopt's tolerance on each inner row"),
       IWANDER_SCALAR(solver.inner_constraint_tolerance)},
      {realField("solver.constraint_backoff", 1, "m/s", 0.0, false, 0.1, false, "-", "not in paper",
            "SLSQP imposes each CBF row >= this"),
       IWANDER_SCALAR(solver.constraint_backoff)},
      {positiveField("solver.feasibility_tolerance", 1, "m/s", "-", "not in paper",
                "the plan must keep every exact row to this plus its slack"),
       IWANDER_SCALAR(solver.feasibility_tolerance)},
      {positiveField("solver.relative_cost_tolerance", 1, "", "-", "not in paper",
                "SLSQP's ftol_rel per inner solve"),
       IWANDER_SCALAR(solver.relative_cost_tolerance)},
      {integerField("solver.max_inner_iterations", 1, 100000, "", "-", "not in paper",
               "SLSQP evaluations per inner solve"),
       IWANDER_SCALAR(solver.max_inner_iterations)},
      {integerField("solver.max_outer_iterations", 1, 1000, "", "-", "not in paper",
               "working-set updates per step"),
       IWANDER_SCALAR(solver.max_outer_iterations)},
      {positiveField("solver.max_solve_time_s", 1, "s", "-", "not in paper",
                "wall-clock budget of one step"),
       IWANDER_SCALAR(solver.max_solve_time_s)},
      {nonNegativeField("solver.working_set_margin", 1, "m/s", "-", "not in paper",
                   "rows below this at the warm start enter the first working set"),
       IWANDER_SCALAR(solver.working_set_margin)},
      {realField("solver.bound_activation_ratio", 1, "", 0.0, true, 1.0, false, "-", "not in paper",
            "an input bound enters the working set above this fraction of the limit"),
       IWANDER_SCALAR(solver.bound_activation_ratio)},
      {positiveField("braking.deceleration", 3, "m/s^2, m/s^2, rad/s^2", "-", "not in paper",
                "braking profile's deceleration limit"),
       IWANDER_TRIPLE(braking.deceleration)},
      {positiveField("braking.jerk", 3, "m/s^3, m/s^3, rad/s^3", "-", "not in paper",
                "braking profile's jerk limit"),
       IWANDER_TRIPLE(braking.jerk)},
  };
}

#undef IWANDER_SCALAR
#undef IWANDER_TRIPLE
#undef IWANDER_ENUM


std::vector<SettingsField<VariableAdmittanceSettings>> makeBaselineTable() {
  using S = VariableAdmittanceSettings;
  return {
      {nonNegativeField("max_extra_damping", 1, "N s/m", "D_max", "Table II",
                        "extra damping near obstacles at full strength"),
       IWANDER_FIELD_SCALAR(S, max_extra_damping)},
      {positiveField("activation_distance", 1, "m", "d_0", "Table II",
                     "no extra damping beyond this distance"),
       IWANDER_FIELD_SCALAR(S, activation_distance)},
      {nonNegativeField("saturation_distance", 1, "m", "d_min", "Table II",
                        "full extra damping inside this distance"),
       IWANDER_FIELD_SCALAR(S, saturation_distance)},
      {nonNegativeField("obstacle_cluster_gap", 1, "m", "-", "not in paper",
                        "points closer than this are one obstacle, one damping term"),
       IWANDER_FIELD_SCALAR(S, obstacle_cluster_gap)},
  };
}

}  // namespace

FieldSpec realField(const char* key, int size, const char* unit, double lower, bool lower_open,
               double upper, bool upper_open, const char* symbol, const char* source,
               const char* doc) {
  return {key, FieldType::kReal, size, unit, lower, upper, lower_open, upper_open, {}, symbol,
          source, doc};
}
FieldSpec positiveField(const char* key, int size, const char* unit, const char* symbol,
                   const char* source, const char* doc) {
  return realField(key, size, unit, 0.0, true, kInf, true, symbol, source, doc);
}
FieldSpec nonNegativeField(const char* key, int size, const char* unit, const char* symbol,
                      const char* source, const char* doc) {
  return realField(key, size, unit, 0.0, false, kInf, true, symbol, source, doc);
}
FieldSpec integerField(const char* key, int lower, int upper, const char* unit, const char* symbol,
                  const char* source, const char* doc) {
  return {key, FieldType::kInteger, 1, unit, static_cast<double>(lower), static_cast<double>(upper),
          false, false, {}, symbol, source, doc};
}
FieldSpec choiceField(const char* key, std::vector<const char*> names, const char* source,
                 const char* doc) {
  const double last = static_cast<double>(names.size()) - 1.0;
  return {key, FieldType::kChoice, 1, "", 0.0, last, false, false, std::move(names), "-",
          source, doc};
}

const std::vector<SettingsField<VariableAdmittanceSettings>>& variableAdmittanceSettingsFields() {
  static const auto table = makeBaselineTable();
  return table;
}

// Shortest text that reads back as the same double ("0.1", "1e-08", "20").
std::string numberText(double v) {
  if (std::floor(v) == v && std::fabs(v) < 1e15) {  // an integral value as an integer: "100000"
    return std::to_string(static_cast<long long>(v));
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

const std::vector<SettingsField<CbmpcSettings>>& cbmpcSettingsFields() {
  static const std::vector<Field> table = makeTable();
  return table;
}

const SettingsField<CbmpcSettings>* findCbmpcSettingsField(const std::string& key) {
  for (const Field& f : cbmpcSettingsFields()) {
    if (key == f.spec.key) return &f;
  }
  return nullptr;
}

std::string rangeText(const FieldSpec& spec) {
  if (spec.type == FieldType::kChoice) {
    std::string text;
    for (const char* name : spec.choices) text += (text.empty() ? "" : " | ") + std::string(name);
    return text;
  }
  return std::string(spec.lower_open ? "(" : "[") + numberText(spec.lower) + ", " +
         numberText(spec.upper) + (spec.upper_open ? ")" : "]");
}

const char* choiceName(const FieldSpec& spec, double value) {
  for (std::size_t i = 0; i < spec.choices.size(); ++i) {
    if (value == static_cast<double>(i)) return spec.choices[i];
  }
  return nullptr;
}

int choiceIndex(const FieldSpec& spec, const std::string& name) {
  for (std::size_t i = 0; i < spec.choices.size(); ++i) {
    if (name == spec.choices[i]) return static_cast<int>(i);
  }
  return -1;
}

std::string valueText(const FieldSpec& spec, double value) {
  if (spec.type == FieldType::kChoice) {
    const char* name = choiceName(spec, value);
    return name ? name : numberText(value);
  }
  return numberText(value);
}

void checkField(const FieldSpec& spec, int component, double value,
                std::vector<SettingsViolation>& out) {
  // NaN fails every comparison, so each test is written as "holds", not "fails".
  const bool above = spec.lower_open ? value > spec.lower : value >= spec.lower;
  const bool below = spec.upper_open ? value < spec.upper : value <= spec.upper;
  const bool integral = spec.type == FieldType::kReal || std::floor(value) == value;
  if (std::isfinite(value) && above && below && integral) return;
  std::string key = spec.key;
  if (spec.size > 1) key += "[" + std::to_string(component) + "]";
  std::string why;
  if (spec.type == FieldType::kChoice) {
    for (std::size_t i = 0; i < spec.choices.size(); ++i) {
      why += (i == 0 ? "must be " : " or ") + std::to_string(i) + " (" + spec.choices[i] + ")";
    }
  } else if (std::isinf(spec.lower) && std::isinf(spec.upper)) {
    why = "must be finite";
  } else if (std::isinf(spec.upper)) {
    why = std::string("must be finite and ") + (spec.lower_open ? "> " : ">= ") +
          numberText(spec.lower);
  } else {
    why = std::string("must be ") + (spec.type == FieldType::kInteger ? "an integer " : "") +
          "in " + rangeText(spec);
  }
  if (spec.unit[0] != '\0') why += std::string(" [") + spec.unit + "]";
  out.push_back({key, "is " + numberText(value) + ", " + why});
}

}  // namespace iwander_cbmpc
