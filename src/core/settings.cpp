#include "iwander_cbmpc/core/settings.h"

#include "iwander_cbmpc/core/settings_fields.h"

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
  checkFields(cbmpcSettingsFields(), *this, out);  // the ranges of settings_fields.cpp
  return out;
}

std::vector<SettingsViolation> validate(const VariableAdmittanceSettings& s) {
  std::vector<SettingsViolation> out;
  Checker c(out);
  checkAdmittance(c, "admittance.", s.admittance);
  checkFields(variableAdmittanceSettingsFields(), s, out);  // settings_fields.cpp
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
