#include "parameter_loader.h"

#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "iwander_cbmpc/core/safe_envelope.h"

namespace iwander_cbmpc {
namespace ros_node {
namespace {

using XmlRpc::XmlRpcValue;

// One row of the table: how to read a value of the right type into the config, and print it.
struct Entry {
  std::string key;
  std::function<bool(const XmlRpcValue&, NodeConfig&, std::string&)> read;
  std::function<std::string(const NodeConfig&)> show;
};

bool asDouble(const XmlRpcValue& v, double& out) {
  if (v.getType() == XmlRpcValue::TypeDouble) {
    out = static_cast<double>(XmlRpcValue(v));
    return true;
  }
  if (v.getType() == XmlRpcValue::TypeInt) {
    out = static_cast<int>(XmlRpcValue(v));
    return true;
  }
  return false;
}

template <typename Get>
Entry doubleEntry(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            if (!asDouble(v, get(c))) {
              why = "expected a number";
              return false;
            }
            return true;
          },
          [get](const NodeConfig& c) {
            std::ostringstream os;
            os << get(const_cast<NodeConfig&>(c));
            return os.str();
          }};
}

template <typename Get>
Entry inputPenaltyEntry(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            if (v.getType() != XmlRpcValue::TypeString ||
                !parseInputPenalty(static_cast<std::string>(XmlRpcValue(v)), get(c))) {
              why = "expected \"reference_deviation\" or \"absolute\"";
              return false;
            }
            return true;
          },
          [get](const NodeConfig& c) {
            return std::string(toString(get(const_cast<NodeConfig&>(c))));
          }};
}

template <typename Get>
Entry intEntry(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            if (v.getType() != XmlRpcValue::TypeInt) {
              why = "expected an integer";
              return false;
            }
            get(c) = static_cast<int>(XmlRpcValue(v));
            return true;
          },
          [get](const NodeConfig& c) { return std::to_string(get(const_cast<NodeConfig&>(c))); }};
}

template <typename Get>
Entry vector3Entry(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            if (v.getType() != XmlRpcValue::TypeArray || v.size() != 3) {
              why = "expected a list of 3 numbers";
              return false;
            }
            Eigen::Vector3d& out = get(c);
            for (int i = 0; i < 3; ++i) {
              if (!asDouble(v[i], out[i])) {
                why = "expected a list of 3 numbers";
                return false;
              }
            }
            return true;
          },
          [get](const NodeConfig& c) {
            const Eigen::Vector3d& v = get(const_cast<NodeConfig&>(c));
            std::ostringstream os;
            os << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
            return os.str();
          }};
}

template <typename Get>
Entry stringEntry(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
            if (v.getType() != XmlRpcValue::TypeString) {
              why = "expected a string";
              return false;
            }
            get(c) = static_cast<std::string>(XmlRpcValue(v));
            return true;
          },
          [get](const NodeConfig& c) { return get(const_cast<NodeConfig&>(c)); }};
}

std::vector<Entry> table() {
  // Keys mirror the settings structs' field names; units are those documented there.
  return {
      stringEntry("controller", [](NodeConfig& c) -> std::string& { return c.controller; }),
      doubleEntry("rate_hz", [](NodeConfig& c) -> double& { return c.rate_hz; }),
      stringEntry("base_frame", [](NodeConfig& c) -> std::string& { return c.base_frame; }),
      stringEntry("odom_frame", [](NodeConfig& c) -> std::string& { return c.odom_frame; }),
      stringEntry("lidar_front_right_frame",
                  [](NodeConfig& c) -> std::string& { return c.lidar_frames[0]; }),
      stringEntry("lidar_rear_left_frame",
                  [](NodeConfig& c) -> std::string& { return c.lidar_frames[1]; }),
      vector3Entry("admittance/mass",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.admittance.mass; }),
      vector3Entry("admittance/damping",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.admittance.damping; }),
      doubleEntry("footprint/half_length",
                  [](NodeConfig& c) -> double& { return c.cbmpc.footprint.half_length; }),
      doubleEntry("footprint/half_width",
                  [](NodeConfig& c) -> double& { return c.cbmpc.footprint.half_width; }),
      intEntry("ocp/horizon_steps", [](NodeConfig& c) -> int& { return c.cbmpc.ocp.horizon_steps; }),
      doubleEntry("ocp/step_s", [](NodeConfig& c) -> double& { return c.cbmpc.ocp.step_s; }),
      vector3Entry("ocp/weight_tracking",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.ocp.weight_tracking; }),
      vector3Entry("ocp/weight_effort",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.ocp.weight_effort; }),
      vector3Entry("ocp/weight_jerk",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.ocp.weight_jerk; }),
      doubleEntry("ocp/cbf_rate", [](NodeConfig& c) -> double& { return c.cbmpc.ocp.cbf_rate; }),
      vector3Entry("ocp/input_limit",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.ocp.input_limit; }),
      doubleEntry("ocp/slack_weight_linear",
                  [](NodeConfig& c) -> double& { return c.cbmpc.ocp.slack_weight_linear; }),
      doubleEntry("ocp/slack_weight_quadratic",
                  [](NodeConfig& c) -> double& { return c.cbmpc.ocp.slack_weight_quadratic; }),
      intEntry("ocp/max_obstacles", [](NodeConfig& c) -> int& { return c.cbmpc.ocp.max_obstacles; }),
      doubleEntry("ocp/safety_margin",
                  [](NodeConfig& c) -> double& { return c.cbmpc.ocp.safety_margin; }),
      {"ocp/row_face",
       [](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
         if (v.getType() != XmlRpcValue::TypeString ||
             !parseRowFace(static_cast<std::string>(XmlRpcValue(v)), c.cbmpc.ocp.row_face)) {
           why = "expected \"largest_row\" or \"largest_value\"";
           return false;
         }
         return true;
       },
       [](const NodeConfig& c) { return std::string(toString(c.cbmpc.ocp.row_face)); }},
      doubleEntry("ocp/corner_face_margin",
                  [](NodeConfig& c) -> double& { return c.cbmpc.ocp.corner_face_margin; }),
      doubleEntry("ocp/near_end_beam_angle",
                  [](NodeConfig& c) -> double& { return c.cbmpc.ocp.near_end_beam_angle; }),
      inputPenaltyEntry("ocp/effort_term",
                        [](NodeConfig& c) -> InputPenalty& { return c.cbmpc.ocp.effort_term; }),
      inputPenaltyEntry("ocp/jerk_term",
                        [](NodeConfig& c) -> InputPenalty& { return c.cbmpc.ocp.jerk_term; }),
      doubleEntry("ocp/yaw_band", [](NodeConfig& c) -> double& { return c.cbmpc.ocp.yaw_band; }),
      doubleEntry("solver/max_solve_time_s",
                  [](NodeConfig& c) -> double& { return c.cbmpc.solver.max_solve_time_s; }),
      doubleEntry("solver/feasibility_tolerance",
                  [](NodeConfig& c) -> double& { return c.cbmpc.solver.feasibility_tolerance; }),
      intEntry("solver/max_outer_iterations",
               [](NodeConfig& c) -> int& { return c.cbmpc.solver.max_outer_iterations; }),
      vector3Entry("braking/deceleration",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.braking.deceleration; }),
      vector3Entry("braking/jerk",
                   [](NodeConfig& c) -> Eigen::Vector3d& { return c.cbmpc.braking.jerk; }),
      doubleEntry("baseline/max_extra_damping",
                  [](NodeConfig& c) -> double& { return c.admittance_baseline.max_extra_damping; }),
      doubleEntry("baseline/activation_distance",
                  [](NodeConfig& c) -> double& { return c.admittance_baseline.activation_distance; }),
      doubleEntry("baseline/saturation_distance",
                  [](NodeConfig& c) -> double& { return c.admittance_baseline.saturation_distance; }),
      doubleEntry("baseline/obstacle_cluster_gap",
                  [](NodeConfig& c) -> double& { return c.admittance_baseline.obstacle_cluster_gap; }),
      doubleEntry("fusion/voxel_size", [](NodeConfig& c) -> double& { return c.fusion.voxel_size; }),
      doubleEntry("fusion/max_range", [](NodeConfig& c) -> double& { return c.fusion.max_range; }),
      intEntry("fusion/points_per_side",
               [](NodeConfig& c) -> int& { return c.fusion.points_per_side; }),
      intEntry("fusion/max_beams", [](NodeConfig& c) -> int& { return c.fusion.max_beams; }),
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
      doubleEntry("watchdog/scan_timeout_s",
                  [](NodeConfig& c) -> double& { return c.watchdog.scan_timeout_s; }),
      doubleEntry("watchdog/wrench_timeout_s",
                  [](NodeConfig& c) -> double& { return c.watchdog.wrench_timeout_s; }),
      doubleEntry("watchdog/future_tolerance_s",
                  [](NodeConfig& c) -> double& { return c.watchdog.future_tolerance_s; }),
      doubleEntry("watchdog/min_valid_beam_fraction",
                  [](NodeConfig& c) -> double& { return c.watchdog.min_valid_beam_fraction; }),
      doubleEntry("watchdog/max_plausible_force",
                  [](NodeConfig& c) -> double& { return c.watchdog.max_plausible_force; }),
      doubleEntry("watchdog/max_plausible_torque",
                  [](NodeConfig& c) -> double& { return c.watchdog.max_plausible_torque; }),
      doubleEntry("supervisor/deadline_s",
                  [](NodeConfig& c) -> double& { return c.supervisor.deadline_s; }),
      intEntry("supervisor/max_shifted_plan_periods",
               [](NodeConfig& c) -> int& { return c.supervisor.max_shifted_plan_periods; }),
      doubleEntry("test_hooks/solve_latency/probability",
                  [](NodeConfig& c) -> double& { return c.solve_latency.probability; }),
      doubleEntry("test_hooks/solve_latency/scale_s",
                  [](NodeConfig& c) -> double& { return c.solve_latency.scale_s; }),
      doubleEntry("test_hooks/solve_latency/shape",
                  [](NodeConfig& c) -> double& { return c.solve_latency.shape; }),
      doubleEntry("test_hooks/solve_latency/max_delay_s",
                  [](NodeConfig& c) -> double& { return c.solve_latency.max_delay_s; }),
      {"test_hooks/solve_latency/seed",
       [](const XmlRpcValue& v, NodeConfig& c, std::string& why) {
         if (v.getType() != XmlRpcValue::TypeInt || static_cast<int>(XmlRpcValue(v)) < 0) {
           why = "expected an integer >= 0";
           return false;
         }
         c.solve_latency.seed = static_cast<std::uint32_t>(static_cast<int>(XmlRpcValue(v)));
         return true;
       },
       [](const NodeConfig& c) { return std::to_string(c.solve_latency.seed); }},
  };
}

}  // namespace

LoadResult loadNodeConfig(const ros::NodeHandle& private_nh) {
  LoadResult result;
  NodeConfig& c = result.config;
  const std::vector<Entry> entries = table();
  const std::string prefix = private_nh.getNamespace() + "/";
  std::set<std::string> known;
  for (const Entry& e : entries) {
    known.insert(e.key);
    if (!private_nh.hasParam(e.key)) continue;
    XmlRpcValue value;
    private_nh.getParam(e.key, value);
    std::string why;
    if (!e.read(value, c, why)) result.errors.push_back("~" + e.key + ": " + why);
  }
  // Unknown keys are typos until proven otherwise: a misspelt limit must not silently default.
  std::vector<std::string> names;
  if (ros::param::getParamNames(names)) {
    for (const std::string& name : names) {
      if (name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string key = name.substr(prefix.size());
      if (!known.count(key)) result.errors.push_back("~" + key + ": unknown parameter");
    }
  }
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
