// --set KEY=VALUE of the simulation tools: one CB-MPC setting changed from its default, keys and
// values as the node's parameters read them (core/settings_fields.h): "ocp.cbf_rate=0.5",
// "ocp.row_face=largest_value", a triple as "ocp.input_limit=1,1,1.5". For studies of one
// setting's effect (a campaign with another corner margin, say); the settings are validated as a
// whole afterwards, so a value outside its safe range is a usage error, never a run.
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/settings_fields.h"
#include "command_line.h"

namespace iwander_cbmpc {
namespace tools {

// Applies one KEY=VALUE to `settings`; throws UsageError naming what is wrong.
inline void applySettingOverride(const std::string& assignment, CbmpcSettings& settings) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError("--set takes KEY=VALUE, got '" + assignment + "'");
  }
  const std::string key = assignment.substr(0, eq);
  const SettingsField<CbmpcSettings>* field = findCbmpcSettingsField(key);
  if (field == nullptr) throw UsageError("--set: no setting '" + key + "'");
  std::stringstream values(assignment.substr(eq + 1));
  std::string item;
  int component = 0;
  while (std::getline(values, item, ',')) {
    if (component >= field->spec.size) {
      throw UsageError("--set: " + key + " takes " + std::to_string(field->spec.size) +
                       " value(s)");
    }
    double value = 0.0;
    if (field->spec.type == FieldType::kChoice) {
      const int index = choiceIndex(field->spec, item);
      if (index < 0) throw UsageError("--set: " + key + " is one of " + rangeText(field->spec));
      value = index;
    } else {
      char* end = nullptr;
      value = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0') throw UsageError("--set: '" + item + "' is no number");
    }
    field->set(settings, component++, value);
  }
  if (component != field->spec.size) {
    throw UsageError("--set: " + key + " takes " + std::to_string(field->spec.size) +
                     " value(s)");
  }
}

// Throws UsageError with every violated bound when the overridden settings are not valid.
inline void checkOverriddenSettings(const CbmpcSettings& settings) {
  const auto violations = settings.validate();
  if (!violations.empty()) throw UsageError("--set: " + describe(violations));
}

}  // namespace tools
}  // namespace iwander_cbmpc
