// Every input fault maps to its documented action, in the documented order, with a reason; and
// the sector that only one LiDAR covers is what the mounts say it is.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "iwander_cbmpc/core/input_watchdog.h"

namespace {

using namespace iwander_cbmpc;

constexpr double kInf = std::numeric_limits<double>::infinity();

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

TEST(InputWatchdog, ARejectedScanLeavesItsLidarBlindAndNamesTheReason) {
  InputHealth h = healthy();
  h.scan_rejection[1] = "frame_id 'laser' is not 'lidar_rear_left'";
  SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kDegrade);
  EXPECT_EQ(d.lost_lidar, 1);
  EXPECT_NE(d.reason.find("rear-left scan rejected (frame_id 'laser'"), std::string::npos)
      << d.reason;
  h.scan_rejection[0] = "range count mismatch";
  d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("front-right scan rejected (range count mismatch)"), std::string::npos)
      << d.reason;
  // A stale scan is reported as stale, whatever its content.
  h.scan_age_s[0] = kInf;
  d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.reason.find("front-right scan rejected"), std::string::npos) << d.reason;
}

TEST(InputWatchdog, AScanOfZerosIsBlind) {
  // The fraction comes from perception::validBeamFraction, for which zeros are no measurement.
  InputHealth h = healthy();
  h.scan_valid_fraction = {0.0, 0.0};
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("blind (0 % valid beams)"), std::string::npos) << d.reason;
}

TEST(InputWatchdog, AnInputFromAnUnexpectedSourceBrakesAndSaysWhich) {
  InputHealth h = healthy();
  h.input_origin_fault = "scan_front_right published by /driver and /intruder";
  const SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("/driver and /intruder"), std::string::npos) << d.reason;
}

TEST(PublisherMonitor, TwoPublishersWithinTheWindowConflictUntilOneIsSilentForIt) {
  PublisherMonitor m(1.0);
  EXPECT_EQ(m.conflict(0.0), "");
  m.onMessage("/driver", 0.0);
  m.onMessage("/driver", 0.5);
  EXPECT_EQ(m.conflict(0.5), "");
  m.onMessage("/intruder", 0.6);
  EXPECT_EQ(m.conflict(0.6), "/driver and /intruder");
  m.onMessage("/driver", 1.0);
  EXPECT_EQ(m.conflict(1.5), "/driver and /intruder");  // the intruder 0.9 s ago
  m.onMessage("/driver", 1.7);
  EXPECT_EQ(m.conflict(1.7), "");  // the intruder silent for 1.1 s
  m.onMessage("/b", 2.0);
  m.onMessage("/a", 2.0);
  EXPECT_EQ(m.conflict(2.0), "/a, /b and /driver");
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
  for (double bad : {0.0, 1.5, std::nan("")}) {
    WatchdogSettings f;
    f.min_valid_beam_fraction = bad;
    ASSERT_EQ(f.validate().size(), 1u) << bad;
    EXPECT_EQ(f.validate()[0].key, "min_valid_beam_fraction");
  }
  WatchdogSettings w;
  w.max_plausible_force = 0.0;
  w.max_plausible_torque = kInf;
  ASSERT_EQ(w.validate().size(), 2u);
  EXPECT_EQ(w.validate()[0].key, "max_plausible_force");
  EXPECT_EQ(w.validate()[1].key, "max_plausible_torque");
}

TEST(InputWatchdog, BlindLidarIsLost) {
  // A fresh scan with 10 % valid beams sees almost nothing: no evidence of free space. At the
  // threshold (50 %) it is usable; below it the LiDAR counts as lost, like a stale one.
  InputHealth h = healthy();
  h.scan_valid_fraction = {0.1, 1.0};
  SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kDegrade);
  EXPECT_EQ(d.lost_lidar, 0);
  EXPECT_NE(d.reason.find("front-right scan blind (10 % valid beams)"), std::string::npos)
      << d.reason;
  h.scan_valid_fraction = {0.5, 0.5};
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kNormal);
  h.scan_valid_fraction = {1.0, 0.0};  // a rejected (malformed) scan reports 0
  d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kDegrade);
  EXPECT_EQ(d.lost_lidar, 1);
  h.scan_valid_fraction = {0.0, std::nan("")};  // NaN counts as blind
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
  // One stale and one blind: both lost.
  h.scan_valid_fraction = {1.0, 0.2};
  h.scan_age_s = {kInf, 0.01};
  d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("blind"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("never received"), std::string::npos) << d.reason;
}

TEST(InputWatchdog, ImplausibleWrenchBrakes) {
  InputHealth h = healthy();
  h.wrench_force_n = 200.0;  // at the limit: plausible
  h.wrench_torque_nm = 40.0;
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kNormal);
  h.wrench_force_n = 300.0;  // 10x a normal push
  SafetyDecision d = decideSafetyAction(WatchdogSettings(), h);
  EXPECT_EQ(d.action, SafetyAction::kBrake);
  EXPECT_NE(d.reason.find("wrench implausible (300 N"), std::string::npos) << d.reason;
  h.wrench_force_n = 10.0;
  h.wrench_torque_nm = std::nan("");
  EXPECT_EQ(decideSafetyAction(WatchdogSettings(), h).action, SafetyAction::kBrake);
  // A stale wrench is reported first (the wrench's value is then meaningless).
  h.wrench_age_s = kInf;
  EXPECT_NE(decideSafetyAction(WatchdogSettings(), h).reason.find("wrench never received"),
            std::string::npos);
}

// The paper's mounts: front-right (0.45, -0.40) and rear-left (-0.45, 0.40).
LostLidarGuard paperGuard() {
  return LostLidarGuard({Eigen::Vector2d(0.45, -0.40), Eigen::Vector2d(-0.45, 0.40)});
}

TEST(LostLidarGuard, MotionTowardTheLostCornerIsBraked) {
  const LostLidarGuard g = paperGuard();
  EXPECT_TRUE(g.movesToward(0, Eigen::Vector2d(1.0, 0.0)));    // ahead: toward the front-right
  EXPECT_TRUE(g.movesToward(0, Eigen::Vector2d(0.0, -1.0)));   // right
  EXPECT_FALSE(g.movesToward(0, Eigen::Vector2d(-1.0, 0.0)));  // back: the way out
  EXPECT_FALSE(g.movesToward(0, Eigen::Vector2d(0.0, 1.0)));   // left
  EXPECT_TRUE(g.movesToward(1, Eigen::Vector2d(-1.0, 0.0)));
  EXPECT_FALSE(g.movesToward(1, Eigen::Vector2d(1.0, 0.0)));
}

TEST(LostLidarGuard, LimitsPlanarMotionAndTurning) {
  const LostLidarGuard g = paperGuard();
  const Input braked(0.1, -0.05, 0.02);
  // Forward with the front-right LiDAR lost: planar part and yaw take the braking profile.
  EXPECT_EQ(g.limit(Input(0.5, 0.0, 0.3), braked, 0), Input(0.1, -0.05, 0.02));
  // Backing away keeps its planar velocity; the turn is still braked.
  EXPECT_EQ(g.limit(Input(-0.3, 0.0, 0.3), braked, 0), Input(-0.3, 0.0, 0.02));
  // No LiDAR lost: untouched.
  EXPECT_EQ(g.limit(Input(0.5, 0.0, 0.3), braked, -1), Input(0.5, 0.0, 0.3));
  // A mount at the centre gives no direction: nothing planar is trusted.
  const LostLidarGuard centred({Eigen::Vector2d::Zero(), Eigen::Vector2d(-0.45, 0.40)});
  EXPECT_EQ(centred.limit(Input(-0.3, 0.0, 0.0), braked, 0), braked);
}

}  // namespace
