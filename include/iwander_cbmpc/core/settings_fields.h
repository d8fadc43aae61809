// The field table of a settings struct: each setting once, with its key, type, unit, safe
// range, the paper's symbol, where its default comes from and one line of doc. The default is
// read off a default-constructed struct (settings.h holds it and says why it is that value).
//
// What the table drives: validate() of the struct, the ROS node's parameter reading (key
// "ocp.step_s" is the private parameter "ocp/step_s"), the C API's settings mapping and its
// error messages, and the commented YAML and README tables that cbmpc_settings_table prints
// (test_settings_docs fails when the shipped ones differ). A new setting is one member in
// settings.h and one row in settings_fields.cpp.
#pragma once

#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"

namespace iwander_cbmpc {

enum class FieldType {
  kReal,     ///< a finite double within the range
  kInteger,  ///< an int within the range
  kChoice,   ///< an enum: its value is an index into `choices`, read and written by name
};

/// What a setting is, without how to reach it.
struct FieldSpec {
  const char* key;   ///< "ocp.step_s": group and member name
  FieldType type;
  int size;          ///< 1, or 3 for a per-channel triple (x, y, theta) / (vx, vy, omega)
  const char* unit;  ///< "s"; per channel "m/s, m/s, rad/s"; "" for a pure number
  double lower;      ///< the safe range of every component
  double upper;
  bool lower_open;   ///< (lower instead of [lower
  bool upper_open;   ///< upper) instead of upper]
  std::vector<const char*> choices;  ///< kChoice: the names of the values 0, 1, ...
  const char* symbol;  ///< the paper's symbol or a short name ("T", "N_obs", "-")
  const char* source;  ///< where the default comes from: "Table II", "Sec. II", "not in paper"
  const char* doc;     ///< one line
};

/// A FieldSpec and the member it describes. Values pass as double: every int and enum value
/// of a setting is exact in a double.
template <typename Settings>
struct SettingsField {
  FieldSpec spec;
  double (*get)(const Settings&, int component);
  void (*set)(Settings&, int component, double value);
};

/// Accessors of a member of a settings struct for a table row: a scalar (double, int or an enum
/// with int values) or a triple (Eigen::Vector3d).
#define IWANDER_FIELD_SCALAR(Settings, member)                                          \
  [](const Settings& s, int) { return static_cast<double>(s.member); },                 \
      [](Settings& s, int, double v) { s.member = static_cast<decltype(s.member)>(v); }
#define IWANDER_FIELD_ENUM(Settings, member)                                                 \
  [](const Settings& s, int) { return static_cast<double>(static_cast<int>(s.member)); },    \
      [](Settings& s, int, double v) {                                                       \
        s.member = static_cast<decltype(s.member)>(static_cast<int>(v));                     \
      }
#define IWANDER_FIELD_TRIPLE(Settings, member)                  \
  [](const Settings& s, int i) { return s.member[i]; },         \
      [](Settings& s, int i, double v) { s.member[i] = v; }

/// Row specs for the common kinds of setting.
FieldSpec realField(const char* key, int size, const char* unit, double lower, bool lower_open,
                    double upper, bool upper_open, const char* symbol, const char* source,
                    const char* doc);
FieldSpec positiveField(const char* key, int size, const char* unit, const char* symbol,
                        const char* source, const char* doc);
FieldSpec nonNegativeField(const char* key, int size, const char* unit, const char* symbol,
                           const char* source, const char* doc);
FieldSpec integerField(const char* key, int lower, int upper, const char* unit,
                       const char* symbol, const char* source, const char* doc);
FieldSpec choiceField(const char* key, std::vector<const char*> names, const char* source,
                      const char* doc);

/// The table of CbmpcSettings, in the order of settings.h.
const std::vector<SettingsField<CbmpcSettings>>& cbmpcSettingsFields();
/// The row of `key` ("ocp.step_s"); nullptr when there is none.
const SettingsField<CbmpcSettings>* findCbmpcSettingsField(const std::string& key);

/// The AC baseline's own settings (its admittance is the CB-MPC's), keys as the node's
/// baseline/* parameters without the prefix.
const std::vector<SettingsField<VariableAdmittanceSettings>>& variableAdmittanceSettingsFields();

/// "(0, inf)", "[2, 200]", "[0, 0.785398]", "absolute | reference_deviation".
std::string rangeText(const FieldSpec& spec);
/// A choice's name for `value`, or nullptr when value is none of them.
const char* choiceName(const FieldSpec& spec, double value);
/// The index of `name` among the choices, or -1.
int choiceIndex(const FieldSpec& spec, const std::string& name);
/// The shortest text that reads back as the same double: "0.1", "1e-08", "20".
std::string numberText(double value);
/// A component's value as the YAML and README show it: "0.1", "1e+04", "largest_row".
std::string valueText(const FieldSpec& spec, double value);

/// Appends a violation when component `component` of a setting is outside its range (keys as
/// "ocp.weight_jerk[2]" for a triple).
void checkField(const FieldSpec& spec, int component, double value,
                std::vector<SettingsViolation>& out);

template <typename Settings>
void checkFields(const std::vector<SettingsField<Settings>>& table, const Settings& settings,
                 std::vector<SettingsViolation>& out) {
  for (const auto& field : table) {
    for (int i = 0; i < field.spec.size; ++i) checkField(field.spec, i, field.get(settings, i), out);
  }
}

}  // namespace iwander_cbmpc
