#include "iwander_cbmpc/core/settings.h"

#include <cmath>
#include <sstream>

namespace iwander_cbmpc {
namespace {

class Checker {
 public:
  explicit Checker(std::vector<SettingsViolation>& out) : out_(out) {}

  // NaN fails every comparison, so each check is written as "holds", not "fails".
  void positive(const std::string& key, double v, const char* unit) {
    if (!(std::isfinite(v) && v > 0.0)) add(key, v, std::string("must be finite and > 0 ") + unit);
  }
  void nonNegative(const std::string& key, double v, const char* unit) {
    if (!(std::isfinite(v) && v >= 0.0)) add(key, v, std::string("must be finite and >= 0 ") + unit);
  }
  void positive3(const std::string& key, const Eigen::Vector3d& v, const char* unit) {
    for (int d = 0; d < 3; ++d) positive(key + "[" + std::to_string(d) + "]", v[d], unit);
  }
  void nonNegative3(const std::string& key, const Eigen::Vector3d& v, const char* unit) {
    for (int d = 0; d < 3; ++d) nonNegative(key + "[" + std::to_string(d) + "]", v[d], unit);
  }
  void intRange(const std::string& key, int v, int lo, int hi) {
    if (v < lo || v > hi) {
      add(key, v, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  }
  void add(const std::string& key, double v, const std::string& why) {
    std::ostringstream os;
    os << "is " << v << ", " << why;
    out_.push_back({key, os.str()});
  }

 private:
  std::vector<SettingsViolation>& out_;
};

void checkAdmittance(Checker& c, const std::string& prefix, const AdmittanceSettings& a) {
  c.positive3(prefix + "mass", a.mass, "[kg, kg, kg m^2]");
  c.positive3(prefix + "damping", a.damping, "[N s/m, N s/m, N m s/rad]");
}

}  // namespace

const char* toString(RowFace rule) {
  switch (rule) {
    case RowFace::kLargestValue: return "largest_value";
    case RowFace::kLargestRow: return "largest_row";
  }
  return "unknown";
}

bool parseRowFace(const std::string& text, RowFace& rule) {
  for (RowFace r : {RowFace::kLargestValue, RowFace::kLargestRow}) {
    if (text == toString(r)) {
      rule = r;
      return true;
    }
  }
  return false;
}

const char* toString(InputPenalty term) {
  switch (term) {
    case InputPenalty::kAbsolute: return "absolute";
    case InputPenalty::kReferenceDeviation: return "reference_deviation";
  }
  return "unknown";
}

bool parseInputPenalty(const std::string& text, InputPenalty& term) {
  for (InputPenalty t : {InputPenalty::kAbsolute, InputPenalty::kReferenceDeviation}) {
    if (text == toString(t)) {
      term = t;
      return true;
    }
  }
  return false;
}

std::vector<SettingsViolation> CbmpcSettings::validate() const {
  std::vector<SettingsViolation> out;
  Checker c(out);
  checkAdmittance(c, "admittance.", admittance);
  c.positive("footprint.half_length", footprint.half_length, "[m]");
  c.positive("footprint.half_width", footprint.half_width, "[m]");
  // 200 steps is far beyond any useful horizon; the bound keeps allocations sane.
  c.intRange("ocp.horizon_steps", ocp.horizon_steps, 2, 200);
  c.positive("ocp.step_s", ocp.step_s, "[s]");
  c.positive3("ocp.weight_tracking", ocp.weight_tracking, "");
  c.positive3("ocp.weight_effort", ocp.weight_effort, "");
  c.nonNegative3("ocp.weight_jerk", ocp.weight_jerk, "");
  c.positive("ocp.cbf_rate", ocp.cbf_rate, "[1/s]");
  c.positive3("ocp.input_limit", ocp.input_limit, "[m/s, m/s, rad/s]");
  c.nonNegative("ocp.slack_weight_linear", ocp.slack_weight_linear, "");
  c.positive("ocp.slack_weight_quadratic", ocp.slack_weight_quadratic, "");
  c.intRange("ocp.max_obstacles", ocp.max_obstacles, 0, 1000);
  c.nonNegative("ocp.safety_margin", ocp.safety_margin, "[m]");
  if (ocp.row_face != RowFace::kLargestValue && ocp.row_face != RowFace::kLargestRow) {
    c.add("ocp.row_face", static_cast<int>(ocp.row_face),
          "must be 0 (largest_value) or 1 (largest_row)");
  }
  c.nonNegative("ocp.corner_face_margin", ocp.corner_face_margin, "[m]");
  // Beyond pi/4 no beam would be far enough from both faces' lines: pi/4 is "larger face only".
  if (!(ocp.near_end_beam_angle >= 0.0 && ocp.near_end_beam_angle <= std::atan(1.0))) {
    c.add("ocp.near_end_beam_angle", ocp.near_end_beam_angle, "must be in [0, pi/4] [rad]");
  }
  if (!std::isfinite(ocp.yaw_band)) {
    c.add("ocp.yaw_band", ocp.yaw_band, "must be finite (negative: no yaw band) [rad/s]");
  }
  for (const auto& [key, term] : {std::pair<const char*, InputPenalty>{"ocp.effort_term",
                                                                       ocp.effort_term},
                                   {"ocp.jerk_term", ocp.jerk_term}}) {
    if (term != InputPenalty::kAbsolute && term != InputPenalty::kReferenceDeviation) {
      c.add(key, static_cast<int>(term), "must be 0 (absolute) or 1 (reference_deviation)");
    }
  }
  c.positive("solver.inner_constraint_tolerance", solver.inner_constraint_tolerance, "[m/s]");
  c.positive("solver.feasibility_tolerance", solver.feasibility_tolerance, "[m/s]");
  c.nonNegative("solver.constraint_backoff", solver.constraint_backoff, "[m/s]");
  if (std::isfinite(solver.constraint_backoff) && std::isfinite(solver.feasibility_tolerance) &&
      solver.constraint_backoff > 0.1) {
    c.add("solver.constraint_backoff", solver.constraint_backoff, "must be <= 0.1 m/s");
  }
  c.positive("solver.relative_cost_tolerance", solver.relative_cost_tolerance, "");
  c.intRange("solver.max_inner_iterations", solver.max_inner_iterations, 1, 100000);
  c.intRange("solver.max_outer_iterations", solver.max_outer_iterations, 1, 1000);
  c.positive("solver.max_solve_time_s", solver.max_solve_time_s, "[s]");
  c.nonNegative("solver.working_set_margin", solver.working_set_margin, "[m/s]");
  if (!(solver.bound_activation_ratio > 0.0 && solver.bound_activation_ratio <= 1.0)) {
    c.add("solver.bound_activation_ratio", solver.bound_activation_ratio, "must be in (0, 1]");
  }
  c.positive3("braking.deceleration", braking.deceleration, "[m/s^2, m/s^2, rad/s^2]");
  c.positive3("braking.jerk", braking.jerk, "[m/s^3, m/s^3, rad/s^3]");
  return out;
}

std::vector<SettingsViolation> validate(const VariableAdmittanceSettings& s) {
  std::vector<SettingsViolation> out;
  Checker c(out);
  checkAdmittance(c, "admittance.", s.admittance);
  c.nonNegative("max_extra_damping", s.max_extra_damping, "[N s/m]");
  c.nonNegative("saturation_distance", s.saturation_distance, "[m]");
  c.positive("activation_distance", s.activation_distance, "[m]");
  c.nonNegative("obstacle_cluster_gap", s.obstacle_cluster_gap, "[m]");
  if (std::isfinite(s.activation_distance) && std::isfinite(s.saturation_distance) &&
      !(s.activation_distance > s.saturation_distance)) {
    c.add("activation_distance", s.activation_distance, "must exceed saturation_distance");
  }
  return out;
}

std::string describe(const std::vector<SettingsViolation>& violations) {
  std::string text;
  for (const auto& v : violations) {
    if (!text.empty()) text += "; ";
    text += v.key + ": " + v.message;
  }
  return text;
}

}  // namespace iwander_cbmpc
