// The safe envelope: the defaults (Table II) lie inside it, each unsafe value that validate()
// accepts is reported under its own key with the bound, and the bounds themselves are inside.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/safe_envelope.h"

namespace {

using namespace iwander_cbmpc;

struct Config {
  CbmpcSettings cbmpc;
  WatchdogSettings watchdog;
  double rate_hz = 10.0;
};

std::vector<SettingsViolation> check(const Config& c) {
  return checkSafeEnvelope(c.cbmpc, c.watchdog, c.rate_hz);
}

TEST(SafeEnvelope, TheDefaultsAreInside) {
  const Config c;
  ASSERT_TRUE(c.cbmpc.validate().empty());
  ASSERT_TRUE(c.watchdog.validate().empty());
  EXPECT_TRUE(check(c).empty()) << describe(check(c));
}

// Each value armed the node before the envelope existed (and then drove it through a wall);
// each is accepted by validate() and refused by the envelope, under its own key only.
TEST(SafeEnvelope, EachUnsafeValueIsRefusedUnderItsOwnKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::string, std::function<void(Config&)>>> cases = {
      {"rate_hz", [](Config& c) { c.rate_hz = 0.5; }},
      {"rate_hz", [](Config& c) { c.rate_hz = 20.0; }},
      {"rate_hz", [nan](Config& c) { c.rate_hz = nan; }},
      {"footprint.half_length", [](Config& c) { c.cbmpc.footprint.half_length = 0.005; }},
      {"footprint.half_width", [](Config& c) { c.cbmpc.footprint.half_width = 0.005; }},
      {"footprint.half_width", [](Config& c) { c.cbmpc.footprint.half_width = 3.0; }},
      {"ocp.safety_margin", [](Config& c) { c.cbmpc.ocp.safety_margin = 0.0; }},
      {"ocp.cbf_rate", [](Config& c) { c.cbmpc.ocp.cbf_rate = 50.0; }},
      {"ocp.input_limit[0]", [](Config& c) { c.cbmpc.ocp.input_limit[0] = 10.0; }},
      {"ocp.input_limit[2]", [](Config& c) { c.cbmpc.ocp.input_limit[2] = 10.0; }},
      {"ocp.horizon_steps", [](Config& c) { c.cbmpc.ocp.horizon_steps = 4; }},  // 0.4 s < 1 s
      {"watchdog.scan_timeout_s", [](Config& c) { c.watchdog.scan_timeout_s = 1e6; }},
      {"watchdog.wrench_timeout_s", [](Config& c) { c.watchdog.wrench_timeout_s = 1e6; }},
      {"watchdog.future_tolerance_s", [](Config& c) { c.watchdog.future_tolerance_s = 10.0; }},
      {"watchdog.min_valid_beam_fraction",
       [](Config& c) { c.watchdog.min_valid_beam_fraction = 1e-9; }},
      {"watchdog.max_plausible_force", [](Config& c) { c.watchdog.max_plausible_force = 1e5; }},
      {"watchdog.max_plausible_torque", [](Config& c) { c.watchdog.max_plausible_torque = 1e4; }},
  };
  for (const auto& [key, apply] : cases) {
    Config c;
    apply(c);
    if (key != "rate_hz") {
      ASSERT_TRUE(c.cbmpc.validate().empty()) << key << " is refused by validate() already";
      ASSERT_TRUE(c.watchdog.validate().empty()) << key << " is refused by validate() already";
    }
    const std::vector<SettingsViolation> v = check(c);
    ASSERT_EQ(v.size(), 1u) << key << ":" << describe(v);
    EXPECT_EQ(v[0].key, key);
    EXPECT_NE(v[0].message.find("safe envelope"), std::string::npos) << v[0].message;
  }
}

TEST(SafeEnvelope, TheBoundsArePartOfIt) {
  Config c;
  c.rate_hz = 10.1;
  c.cbmpc.footprint.half_length = 1.0;
  c.cbmpc.footprint.half_width = 0.25;
  c.cbmpc.ocp.safety_margin = 0.005;
  c.cbmpc.ocp.cbf_rate = 10.0;  // 1 / T
  c.cbmpc.ocp.input_limit = {1.5, 1.5, 2.0};
  c.cbmpc.ocp.horizon_steps = 15;  // 1.5 s: the stop from 1.5 m/s at 1 m/s^2
  c.watchdog.scan_timeout_s = 0.5;
  c.watchdog.wrench_timeout_s = 0.5;
  c.watchdog.future_tolerance_s = 0.5;
  c.watchdog.min_valid_beam_fraction = 0.25;
  c.watchdog.max_plausible_force = 1000.0;
  c.watchdog.max_plausible_torque = 200.0;
  EXPECT_TRUE(check(c).empty()) << describe(check(c));
  c.cbmpc.ocp.horizon_steps = 14;  // 1.4 s
  EXPECT_EQ(check(c).size(), 1u) << describe(check(c));
}

}  // namespace
