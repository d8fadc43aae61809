// Every input fault maps to its documented action, in the documented order, with a reason; and
// the sector that only one LiDAR covers is what the mounts say it is.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/input_watchdog.h"

namespace {

using namespace iwander_cbmpc;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

InputHealth healthy() {
  InputHealth h;
  h.armed = true;
  h.scan_age_s = {0.02, 0.03};
  h.wrench_age_s = 0.01;
  h.tf_available = true;
  h.max_stamp_lead_s = 0.0;
  return h;
}

TEST(InputWatchdog, FreshInputsAreNormal) {
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), healthy());
  EXPECT_EQ(d.action, SafetyAction::kNormal);
  EXPECT_EQ(d.lost_lidar, -1);
}

TEST(InputWatchdog, NotArmedStopsAndSaysWhy) {
  InputHealth h = healthy();
  h.armed = false;
  h.not_armed_reason = "parameter gamma has the wrong type";
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kStop);
  EXPECT_NE(d.reason.find("gamma"), std::string::npos);
}

TEST(InputWatchdog, MissingTfBrakes) {
  InputHealth h = healthy();
  h.tf_available = false;
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
}

TEST(InputWatchdog, StampFromTheFutureBrakes) {
  InputHealth h = healthy();
  h.max_stamp_lead_s = 0.06;  // tolerance 0.05 s
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("future"), std::string::npos);
  h.max_stamp_lead_s = 0.04;
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kNormal);
}

TEST(InputWatchdog, StaleOrMissingWrenchBrakes) {
  InputHealth h = healthy();
  h.wrench_age_s = 0.21;  // timeout 0.2 s
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
  h.wrench_age_s = kInf;
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("never received"), std::string::npos);
  h.wrench_age_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
}

TEST(InputWatchdog, OneLidarLostDegradesAndNamesIt) {
  for (int lidar = 0; lidar < kLidarCount; ++lidar) {
    InputHealth h = healthy();
    h.scan_age_s[lidar] = 0.11;  // timeout 0.1 s
    const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
    EXPECT_EQ(d.action, SafetyAction::kDegrade);
    EXPECT_EQ(d.lost_lidar, lidar);
    EXPECT_NE(d.reason.find(lidar == 0 ? "front-right" : "rear-left"), std::string::npos);
  }
}

TEST(InputWatchdog, BothLidarsLostBrake) {
  InputHealth h = healthy();
  h.scan_age_s = {kInf, 0.5};
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
}

TEST(InputWatchdog, TheWorstFaultWins) {
  // Not armed outranks everything; a missing TF outranks a lost LiDAR.
  InputHealth h = healthy();
  h.scan_age_s[0] = kInf;
  h.tf_available = false;
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
  h.armed = false;
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kStop);
}

TEST(InputWatchdog, RecoveryReturnsToNormal) {
  InputHealth h = healthy();
  h.scan_age_s = {kInf, kInf};
  ASSERT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
  h.scan_age_s = {0.01, 0.01};
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kNormal);
}

TEST(InputWatchdog, SettingsValidate) {
  WatchdogSettings s;
  EXPECT_TRUE(s.validate().empty());
  s.scan_timeout_s = 0.0;
  s.future_tolerance_s = -1.0;
  EXPECT_EQ(s.validate().size(), 2u);
}

// The paper's mounts: front-right LiDAR yawed -90 deg, rear-left +90 deg, each seeing
// -90 .. +180 deg of its own frame. Front-right then covers base directions -180 .. +90 deg,
// rear-left 0 .. 270 deg: only the front-right one sees the front-right quadrant (-90 .. 0),
// only the rear-left one the rear-left quadrant (90 .. 180).
SectorCoverage paperCoverage() { return SectorCoverage({-kPi / 2, kPi / 2}, -kPi / 2, kPi); }

TEST(SectorCoverage, ExclusiveQuadrantsOfThePaperMounts) {
  const SectorCoverage c = paperCoverage();
  const double deg = kPi / 180.0;
  EXPECT_TRUE(c.onlyCoveredBy(0, -45 * deg));
  EXPECT_FALSE(c.onlyCoveredBy(1, -45 * deg));
  EXPECT_TRUE(c.onlyCoveredBy(1, 135 * deg));
  EXPECT_FALSE(c.onlyCoveredBy(0, 135 * deg));
  for (double a : {10.0, 45.0, 80.0, -100.0, -170.0}) {  // both see these
    EXPECT_FALSE(c.onlyCoveredBy(0, a * deg)) << a;
    EXPECT_FALSE(c.onlyCoveredBy(1, a * deg)) << a;
  }
}

TEST(SectorCoverage, BrakesOnlyMotionIntoTheLostSector) {
  const SectorCoverage c = paperCoverage();
  const Eigen::Vector2d braked(0.1, -0.1);
  // Forward-right with the front-right LiDAR lost: braked; yaw rate kept.
  const Input into(0.5, -0.5, 0.2);
  EXPECT_EQ(c.limit(into, braked, 0), Input(0.1, -0.1, 0.2));
  // The same motion with the rear-left LiDAR lost is seen by the front-right one: untouched.
  EXPECT_EQ(c.limit(into, braked, 1), into);
  // Straight ahead is seen by both: untouched.
  EXPECT_EQ(c.limit(Input(0.5, 0.0, 0.0), braked, 0), Input(0.5, 0.0, 0.0));
  // No LiDAR lost: untouched.
  EXPECT_EQ(c.limit(into, braked, -1), into);
}

}  // namespace
