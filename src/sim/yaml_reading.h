// Reading validated values from YAML nodes with messages that name the file and the entry:
// the world file and map file readers share it. Internal to the sim library.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string>

#include "iwander_cbmpc/core/types.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {
namespace yaml_reading {

[[noreturn]] inline void fail(const std::string& source, const std::string& where,
                       const std::string& what) {
  throw WorldFileError(source + ": " + where + ": " + what);
}

inline double readNumber(const YAML::Node& node, const std::string& source, const std::string& where) {
  if (!node.IsScalar()) fail(source, where, "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, where, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(source, where, "must be finite");
  return v;
}

inline Eigen::VectorXd readVector(const YAML::Node& node, std::size_t size, const std::string& source,
                           const std::string& where) {
  if (!node.IsSequence() || node.size() != size) {
    fail(source, where, "expected a sequence of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    v[static_cast<Eigen::Index>(i)] = readNumber(node[i], source, where);
  }
  return v;
}

inline Point2 readPoint(const YAML::Node& node, const std::string& source, const std::string& where) {
  return readVector(node, 2, source, where);
}

// Every key of `map` must be in `allowed`, every key of `required` present.
inline void checkKeys(const YAML::Node& map, const std::set<std::string>& allowed,
               const std::set<std::string>& required, const std::string& source,
               const std::string& where) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (allowed.count(key) == 0) fail(source, where, "unknown key '" + key + "'");
  }
  for (const std::string& key : required) {
    if (!map[key]) fail(source, where, "missing key '" + key + "'");
  }
}

}  // namespace yaml_reading
}  // namespace sim
}  // namespace iwander_cbmpc
