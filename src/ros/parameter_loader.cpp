#include "parameter_loader.h"

#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "iwander_cbmpc/core/safe_envelope.h"
#include "iwander_cbmpc/core/settings_fields.h"
#include "parameter_table.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

using XmlRpc::XmlRpcValue;

using Entry = ParameterEntry<NodeConfig>;

template <typename Get>
Entry doubleEntry(const std::string& key, Get get) {
  return doubleParameter<NodeConfig>(key, get);
}
template <typename Get>
Entry intEntry(const std::string& key, Get get) {
  return intParameter<NodeConfig>(key, get);
}
template <typename Get>
Entry stringEntry(const std::string& key, Get get) {
  return stringParameter<NodeConfig>(key, get);
}

// A row of a field table (core/settings_fields.h) as a parameter below `prefix`: "ocp.step_s"
// is ~ocp/step_s; a triple is a list of 3 numbers, a choice its name. `part` reaches the
// struct the table describes inside NodeConfig.
template <typename Settings>
Entry tableEntry(const SettingsField<Settings>& field, const std::string& prefix,
                 Settings& (*part)(NodeConfig&)) {
  std::string key = prefix + field.spec.key;
  std::replace(key.begin(), key.end(), '.', '/');
  const FieldSpec& spec = field.spec;
  const auto get = field.get;
  const auto set = field.set;
  return {key,
          [spec, set, part](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            Settings& s = part(c);
            if (spec.type == FieldType::kChoice) {
              const int index = v.getType() == XmlRpcValue::TypeString
                                    ? choiceIndex(spec, static_cast<std::string>(XmlRpcValue(v)))
                                    : -1;
              if (index < 0) {
                why = "expected one of: " + rangeText(spec);
                return false;
              }
              set(s, 0, index);
              return true;
            }
            // A value outside its range is refused here, before it is stored: a member's own
            // type may not hold it (a negative seed in a std::uint32_t).
            std::vector<SettingsViolation> outside;
            const auto component = [&](const XmlRpcValue& x, int i) {
              double value = 0.0;
              if (spec.type == FieldType::kInteger) {
                if (x.getType() != XmlRpcValue::TypeInt) return false;
                value = static_cast<int>(XmlRpcValue(x));
              } else if (!asDouble(x, value)) {
                return false;
              }
              checkField(spec, i, value, outside);
              if (outside.empty()) set(s, i, value);
              return true;
            };
            const char* kind = spec.type == FieldType::kInteger ? "an integer" : "a number";
            bool ok = true;
            if (spec.size == 1) {
              ok = component(v, 0);
              if (!ok) why = std::string("expected ") + kind;
            } else {
              ok = v.getType() == XmlRpcValue::TypeArray && v.size() == spec.size;
              for (int i = 0; ok && i < spec.size; ++i) ok = component(v[i], i);
              if (!ok) why = "expected a list of " + std::to_string(spec.size) + " numbers";
            }
            if (ok && !outside.empty()) {
              why = outside.front().message;
              return false;
            }
            return ok;
          },
          [spec, get, part](const NodeConfig& c) {
            const Settings& s = part(const_cast<NodeConfig&>(c));
            std::string text;
            for (int i = 0; i < spec.size; ++i) {
              text += (i == 0 ? "" : ", ") + valueText(spec, get(s, i));
            }
            return spec.size == 1 ? text : "[" + text + "]";
          }};
}

std::vector<Entry> nodeEntries();

std::vector<Entry> table() {
  std::vector<Entry> entries = nodeEntries();
  for (const auto& field : cbmpcSettingsFields()) {
    entries.push_back(
        tableEntry(field, "", +[](NodeConfig& c) -> CbmpcSettings& { return c.cbmpc; }));
  }
  for (const auto& field : variableAdmittanceSettingsFields()) {
    entries.push_back(tableEntry(
        field, "baseline/", +[](NodeConfig& c) -> VariableAdmittanceSettings& {
      return c.admittance_baseline;
    }));
  }
  for (const auto& field : perception::fusionSettingsFields()) {
    entries.push_back(tableEntry(
        field, "fusion/", +[](NodeConfig& c) -> perception::FusionSettings& { return c.fusion; }));
  }
  for (const auto& field : supervisor::supervisorSettingsFields()) {
    entries.push_back(tableEntry(
        field, "supervisor/", +[](NodeConfig& c) -> supervisor::SupervisorSettings& {
          return c.supervisor;
        }));
  }
  for (const auto& field : supervisor::latencyInjectionSettingsFields()) {
    entries.push_back(tableEntry(
        field, "test_hooks/solve_latency/",
        +[](NodeConfig& c) -> supervisor::LatencyInjectionSettings& { return c.solve_latency; }));
  }
  for (const auto& field : watchdogSettingsFields()) {
    entries.push_back(tableEntry(field, "watchdog/", +[](NodeConfig& c) -> WatchdogSettings& {
      return c.watchdog;
    }));
  }
  return entries;
}

// The node's own keys and those of the structs without a field table yet; units are those
// documented in the structs.
std::vector<Entry> nodeEntries() {
  return {
      stringEntry("controller", [](NodeConfig& c) -> std::string& { return c.controller; }),
      doubleEntry("rate_hz", [](NodeConfig& c) -> double& { return c.rate_hz; }),
      stringEntry("base_frame", [](NodeConfig& c) -> std::string& { return c.base_frame; }),
      stringEntry("odom_frame", [](NodeConfig& c) -> std::string& { return c.odom_frame; }),
      stringEntry("lidar_front_right_frame",
                  [](NodeConfig& c) -> std::string& { return c.lidar_frames[0]; }),
      stringEntry("lidar_rear_left_frame",
                  [](NodeConfig& c) -> std::string& { return c.lidar_frames[1]; }),
      // One self-hit box in the base frame (the user's legs, frame struts): [x_min, y_min,
      // x_max, y_max] [m], all heights.
      {"fusion/self_hit_box",
       [](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
         if (v.getType() != XmlRpcValue::TypeArray || v.size() != 4) {
           why = "expected a list of 4 numbers [x_min, y_min, x_max, y_max]";
           return false;
         }
         double b[4];
         for (int i = 0; i < 4; ++i) {
           if (!asDouble(v[i], b[i])) {
             why = "expected a list of 4 numbers [x_min, y_min, x_max, y_max]";
             return false;
           }
         }
         perception::SelfHitBox box;
         box.min = Eigen::Vector3d(b[0], b[1], -std::numeric_limits<double>::infinity());
         box.max = Eigen::Vector3d(b[2], b[3], std::numeric_limits<double>::infinity());
         c.fusion.self_hit_boxes.assign(1, box);
         return true;
       },
       [](const NodeConfig& c) {
         if (c.fusion.self_hit_boxes.empty()) return std::string("none");
         const auto& b = c.fusion.self_hit_boxes.front();
         std::ostringstream os;
         os << "[" << b.min.x() << ", " << b.min.y() << ", " << b.max.x() << ", " << b.max.y() << "]";
         return os.str();
       }},
  };
}

}  // namespace

LoadResult loadNodeConfig(const ros::NodeHandle& private_nh) {
  LoadResult result;
  NodeConfig& c = result.config;
  const std::vector<Entry> entries = table();
  readParameters(private_nh, entries, c, result.errors);
  // The derived values follow their source unless given explicitly.
  if (!private_nh.hasParam("rate_hz") && c.cbmpc.ocp.step_s > 0.0) c.rate_hz = 1.0 / c.cbmpc.ocp.step_s;
  applyDerivedSettings(c);

  if (c.controller != "cbmpc" && c.controller != "admittance") {
    result.errors.push_back("~controller: '" + c.controller + "', expected cbmpc or admittance");
  }
  if (!(c.rate_hz > 0.0 && c.rate_hz <= 1000.0)) {
    result.errors.push_back("~rate_hz: must be in (0, 1000]");
  }
  const auto add = [&](const char* section, const std::vector<SettingsViolation>& v) {
    for (const auto& x : v) result.errors.push_back(std::string(section) + x.key + ": " + x.message);
  };
  add("", c.cbmpc.validate());
  add("baseline/", validate(c.admittance_baseline));
  add("fusion/", c.fusion.validate());
  add("watchdog/", c.watchdog.validate());
  for (auto x : c.supervisor.validate(c.cbmpc.ocp.step_s)) {
    std::replace(x.key.begin(), x.key.end(), '.', '/');
    result.errors.push_back("~" + x.key + ": " + x.message);
  }
  for (auto x : c.solve_latency.validate()) {
    std::replace(x.key.begin(), x.key.end(), '.', '/');
    result.errors.push_back("~" + x.key + ": " + x.message);
  }
  // Only values each struct accepts are judged against the envelope: one reason per field.
  if (result.errors.empty()) {
    std::vector<SettingsViolation> outside = checkSafeEnvelope(c.cbmpc, c.watchdog, c.rate_hz);
    for (const auto& x : c.supervisor.checkSafeEnvelope(c.cbmpc.ocp.step_s)) outside.push_back(x);
    for (auto x : c.fusion.checkSafeEnvelope(c.cbmpc.ocp.safety_margin)) {
      x.key = "fusion." + x.key;
      outside.push_back(x);
    }
    for (const auto& x : outside) {
      std::string key = x.key;
      std::replace(key.begin(), key.end(), '.', '/');
      result.errors.push_back("~" + key + ": " + x.message);
    }
  }

  for (const Entry& e : entries) result.effective.push_back(e.key + " = " + e.show(c));
  return result;
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
