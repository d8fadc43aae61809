// A node's private parameters as a table: each key has one type and one destination in the
// node's config struct. readParameters() reads the keys that are set, and reports a value of
// the wrong type and every private key that is not in the table (a typo must not silently keep
// a default); roscpp's nh.param() would take the default on both. Both nodes read their
// parameters this way and refuse to run (controller: not armed; simulator: exit 1) on any
// report.
#pragma once

#include <ros/node_handle.h>
#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace iwander_cbmpc {
namespace ros_node {

/// One row: how to read a value of the right type into the config, and how to print it.
template <typename Config>
struct ParameterEntry {
  std::string key;  ///< relative to the private namespace: "ocp/step_s"
  std::function<bool(const XmlRpc::XmlRpcValue&, Config&, std::string&)> read;
  std::function<std::string(const Config&)> show;
};

/// An XML-RPC int or double as a double.
inline bool asDouble(const XmlRpc::XmlRpcValue& v, double& out) {
  using XmlRpc::XmlRpcValue;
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

/// Rows for a member reached by `get` (Config& -> T&), T = double, int, bool or std::string.
template <typename Config, typename Get>
ParameterEntry<Config> doubleParameter(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpc::XmlRpcValue& v, Config& c, std::string& why) {
            if (asDouble(v, get(c))) return true;
            why = "expected a number";
            return false;
          },
          [get](const Config& c) {
            std::ostringstream os;
            os << get(const_cast<Config&>(c));
            return os.str();
          }};
}

template <typename Config, typename Get>
ParameterEntry<Config> intParameter(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpc::XmlRpcValue& v, Config& c, std::string& why) {
            if (v.getType() != XmlRpc::XmlRpcValue::TypeInt) {
              why = "expected an integer";
              return false;
            }
            get(c) = static_cast<int>(XmlRpc::XmlRpcValue(v));
            return true;
          },
          [get](const Config& c) { return std::to_string(get(const_cast<Config&>(c))); }};
}

template <typename Config, typename Get>
ParameterEntry<Config> boolParameter(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpc::XmlRpcValue& v, Config& c, std::string& why) {
            if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
              why = "expected true or false";
              return false;
            }
            get(c) = static_cast<bool>(XmlRpc::XmlRpcValue(v));
            return true;
          },
          [get](const Config& c) { return std::string(get(const_cast<Config&>(c)) ? "true" : "false"); }};
}

template <typename Config, typename Get>
ParameterEntry<Config> stringParameter(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpc::XmlRpcValue& v, Config& c, std::string& why) {
            if (v.getType() != XmlRpc::XmlRpcValue::TypeString) {
              why = "expected a string";
              return false;
            }
            get(c) = static_cast<std::string>(XmlRpc::XmlRpcValue(v));
            return true;
          },
          [get](const Config& c) { return get(const_cast<Config&>(c)); }};
}

/// A list of strings.
template <typename Config, typename Get>
ParameterEntry<Config> stringListParameter(const std::string& key, Get get) {
  return {key,
          [get](const XmlRpc::XmlRpcValue& v, Config& c, std::string& why) {
            using XmlRpc::XmlRpcValue;
            bool ok = v.getType() == XmlRpcValue::TypeArray;
            std::vector<std::string> items;
            for (int i = 0; ok && i < v.size(); ++i) {
              ok = v[i].getType() == XmlRpcValue::TypeString;
              if (ok) items.push_back(static_cast<std::string>(XmlRpcValue(v[i])));
            }
            if (!ok) {
              why = "expected a list of strings";
              return false;
            }
            get(c) = items;
            return true;
          },
          [get](const Config& c) {
            std::string text;
            for (const auto& s : get(const_cast<Config&>(c))) text += (text.empty() ? "" : ", ") + s;
            return "[" + text + "]";
          }};
}

/// Reads every entry whose key is set below `private_nh` into `config`; appends
/// "~key: why" to `errors` for a value the entry refuses and for every private key that no
/// entry has.
template <typename Config>
void readParameters(const ros::NodeHandle& private_nh,
                    const std::vector<ParameterEntry<Config>>& entries, Config& config,
                    std::vector<std::string>& errors) {
  std::set<std::string> known;
  for (const auto& e : entries) {
    known.insert(e.key);
    if (!private_nh.hasParam(e.key)) continue;
    XmlRpc::XmlRpcValue value;
    private_nh.getParam(e.key, value);
    std::string why;
    if (!e.read(value, config, why)) errors.push_back("~" + e.key + ": " + why);
  }
  const std::string prefix = private_nh.getNamespace() + "/";
  std::vector<std::string> names;
  if (ros::param::getParamNames(names)) {
    for (const std::string& name : names) {
      if (name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string key = name.substr(prefix.size());
      if (!known.count(key)) errors.push_back("~" + key + ": unknown parameter");
    }
  }
}

}  // namespace ros_node
}  // namespace iwander_cbmpc
