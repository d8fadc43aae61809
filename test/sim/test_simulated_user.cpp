// The simulated user: every number checked here is computed by hand from the model documented in
// simulated_user.h with the default parameters (K_v = 40 N s/m, D_ff = 20 N s/m, v_pref = 0.8 m/s,
// so the push at rest is (K_v + D_ff) v_pref = 48 N; tau_r = 0.3 s; F_max = 60 N). Time starts at
// a non-zero value: nothing may depend on it starting at zero.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "iwander_cbmpc/sim/point_world.h"
#include "iwander_cbmpc/sim/simulated_user.h"

namespace {

using iwander_cbmpc::Input;
using iwander_cbmpc::Point2;
using iwander_cbmpc::Wrench;
using iwander_cbmpc::sim::ClearanceAhead;
using iwander_cbmpc::sim::PointWorld;
using iwander_cbmpc::sim::SimulatedUser;
using iwander_cbmpc::sim::SimulatedUserSettings;
using iwander_cbmpc::sim::WorldPose;
using Mode = iwander_cbmpc::sim::SimulatedUser::Mode;

constexpr double kT0 = 1234.5;  // [s]
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRestPush = (40.0 + 20.0) * 0.8;  // (K_v + D_ff) v_pref [N]

SimulatedUserSettings quiet() {
  SimulatedUserSettings s;
  s.force_noise_std = 0.0;
  s.torque_noise_std = 0.0;
  return s;
}

// Calls the user every `dt` from `from` (excluded) to `to` (included) with a fixed walker state;
// returns the last wrench.
Wrench hold(SimulatedUser& user, double from, double to, const WorldPose& pose,
            const Input& velocity = Input::Zero(), double dt = 0.01) {
  Wrench w = Wrench::Zero();
  const int n = static_cast<int>(std::lround((to - from) / dt));
  for (int k = 1; k <= n; ++k) w = user.wrench(from + k * dt, pose, velocity);
  return w;
}

bool hasKey(const std::vector<iwander_cbmpc::SettingsViolation>& v, const std::string& key) {
  for (const auto& e : v) {
    if (e.key == key) return true;
  }
  return false;
}

TEST(SimulatedUserSettings, DefaultsAreValidAndEachBadFieldIsReported) {
  EXPECT_TRUE(SimulatedUserSettings().validate().empty());
  struct Case {
    const char* key;
    void (*spoil)(SimulatedUserSettings&);
  };
  const Case cases[] = {
      {"user.mass", [](SimulatedUserSettings& s) { s.mass = 0.0; }},
      {"user.preferred_speed", [](SimulatedUserSettings& s) { s.preferred_speed = std::nan(""); }},
      {"user.max_force", [](SimulatedUserSettings& s) { s.max_force = -1.0; }},
      {"user.reaction_delay_s", [](SimulatedUserSettings& s) { s.reaction_delay_s = -0.1; }},
      {"user.force_noise_std", [](SimulatedUserSettings& s) { s.force_noise_std = kInf; }},
      {"user.clearance_slow", [](SimulatedUserSettings& s) { s.clearance_slow = 0.2; }},
      {"user.blocked_speed_ratio", [](SimulatedUserSettings& s) { s.blocked_speed_ratio = 1.0; }},
      {"user.probe_forward_ratio", [](SimulatedUserSettings& s) { s.probe_forward_ratio = 1.5; }},
      {"user.probe_progress_m", [](SimulatedUserSettings& s) { s.probe_progress_m = -0.1; }},
      {"user.backup_duration_s", [](SimulatedUserSettings& s) { s.backup_duration_s = 0.0; }},
      {"user.backup_turn_rad", [](SimulatedUserSettings& s) { s.backup_turn_rad = 4.0; }},
      {"user.gait_force_amplitude",
       [](SimulatedUserSettings& s) { s.gait_force_amplitude = -1.0; }},
      {"user.gait_frequency_hz", [](SimulatedUserSettings& s) { s.gait_frequency_hz = 0.0; }},
      {"user.gait_phase_rad", [](SimulatedUserSettings& s) { s.gait_phase_rad = kInf; }},
  };
  for (const Case& c : cases) {
    SimulatedUserSettings s;
    c.spoil(s);
    const auto violations = s.validate();
    EXPECT_EQ(violations.size(), 1u) << c.key;
    EXPECT_TRUE(hasKey(violations, c.key)) << c.key;
  }
  SimulatedUserSettings bad;
  bad.mass = -70.0;
  EXPECT_THROW(SimulatedUser::blindfolded(bad, Point2(5.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(SimulatedUser::sighted(SimulatedUserSettings(), {}, ClearanceAhead()),
               std::invalid_argument);
  EXPECT_THROW(SimulatedUser::blindfolded(SimulatedUserSettings(), Point2(std::nan(""), 0.0)),
               std::invalid_argument);
}

TEST(SimulatedUser, AtRestFacingTheGoalPushesForwardWithTheFirstOrderDelay) {
  const WorldPose pose(0.0, 0.0, 0.0);
  auto user = SimulatedUser::blindfolded(quiet(), Point2(5.0, 0.0));
  // Nothing is pushed before the user has reacted at all.
  EXPECT_NEAR(user.wrench(kT0, pose, Input::Zero()).norm(), 0.0, 1e-12);
  // One time constant later: 1 - exp(-1) = 63.2 % of the target, whatever the call rate.
  const Wrench one_tau = user.wrench(kT0 + 0.3, pose, Input::Zero());
  EXPECT_NEAR(one_tau.x(), kRestPush * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_NEAR(one_tau.y(), 0.0, 1e-9);
  EXPECT_NEAR(one_tau.z(), 0.0, 1e-9);
  auto fine = SimulatedUser::blindfolded(quiet(), Point2(5.0, 0.0));
  fine.wrench(kT0, pose, Input::Zero());
  EXPECT_NEAR(hold(fine, kT0, kT0 + 0.3, pose).x(), kRestPush * (1.0 - std::exp(-1.0)), 1e-9);
  // Four time constants (1.2 s, before the blocked timer of 1.5 s fires): 98.2 %.
  EXPECT_NEAR(hold(fine, kT0 + 0.3, kT0 + 1.2, pose).x(), kRestPush * (1.0 - std::exp(-4.0)),
              1e-9);
  EXPECT_EQ(fine.mode(), Mode::kWalking);

  // Without delay the full push comes at the first call with time passed.
  SimulatedUserSettings instant = quiet();
  instant.reaction_delay_s = 0.0;
  auto direct = SimulatedUser::blindfolded(instant, Point2(5.0, 0.0));
  direct.wrench(kT0, pose, Input::Zero());
  EXPECT_NEAR(direct.wrench(kT0 + 0.01, pose, Input::Zero()).x(), kRestPush, 1e-9);
}

TEST(SimulatedUser, TheTorqueTurnsTowardTheGoalWithTheSameDelayAndIsLimited) {
  SimulatedUserSettings s = quiet();
  s.heading_gain = 4.0;  // 4 * 30 deg = 2.09 N m, below the 8 N m limit
  const WorldPose pose(0.0, 0.0, 0.0);
  const double bearing = kPi / 6.0;
  auto user = SimulatedUser::sighted(s, {Point2(5.0 * std::cos(bearing), 5.0 * std::sin(bearing))},
                                     ClearanceAhead());
  user.wrench(kT0, pose, Input::Zero());
  EXPECT_NEAR(user.wrench(kT0 + 0.3, pose, Input::Zero()).z(),
              4.0 * bearing * (1.0 - std::exp(-1.0)), 1e-9);

  // Goal 90 deg to the left: 10 N m/rad * pi/2 = 15.7 N m, limited to 8 N m.
  auto left = SimulatedUser::sighted(quiet(), {Point2(0.0, 5.0)}, ClearanceAhead());
  left.wrench(kT0, pose, Input::Zero());
  EXPECT_NEAR(hold(left, kT0, kT0 + 3.0, pose).z(), 8.0, 1e-3);
}

TEST(SimulatedUser, TheForceIsLimitedToMaxForce) {
  // Walker rolling backward at 1 m/s: target 40 (0.8 + 1) + 20 * 0.8 = 88 N, limited to 60 N.
  const WorldPose pose(0.0, 0.0, 0.0);
  const Input backward(-1.0, 0.0, 0.0);
  auto user = SimulatedUser::sighted(quiet(), {Point2(5.0, 0.0)}, ClearanceAhead());
  user.wrench(kT0, pose, backward);
  const Wrench w = hold(user, kT0, kT0 + 5.0, pose, backward);
  EXPECT_NEAR(w.head<2>().norm(), 60.0, 1e-3);
  EXPECT_GT(w.x(), 0.0);

  // Noise never lifts the force above the limit either.
  SimulatedUserSettings noisy;
  noisy.force_noise_std = 20.0;
  auto shaky = SimulatedUser::sighted(noisy, {Point2(5.0, 0.0)}, ClearanceAhead());
  double largest = 0.0;
  for (int k = 0; k < 2000; ++k) {
    largest = std::max(largest, shaky.wrench(kT0 + 0.01 * k, pose, backward).head<2>().norm());
  }
  EXPECT_LE(largest, 60.0 + 1e-9);
  EXPECT_GT(largest, 59.0);  // the limit is reached, so the check above is not vacuous
}

std::vector<Wrench> sequence(const SimulatedUserSettings& s, int n) {
  auto user = SimulatedUser::sighted(s, {Point2(5.0, 0.0)}, ClearanceAhead());
  std::vector<Wrench> out;
  for (int k = 0; k < n; ++k) out.push_back(user.wrench(kT0 + 0.02 * k, WorldPose::Zero(),
                                                        Input::Zero()));
  return out;
}

TEST(SimulatedUser, NoiseIsSeededGaussianAndOffMeansDeterministic) {
  SimulatedUserSettings off = quiet();
  off.seed = 7;
  SimulatedUserSettings off_other = off;
  off_other.seed = 8;
  EXPECT_EQ(sequence(off, 300), sequence(off_other, 300));

  SimulatedUserSettings a;
  a.seed = 7;
  SimulatedUserSettings b = a;
  b.seed = 8;
  EXPECT_EQ(sequence(a, 300), sequence(a, 300));
  EXPECT_NE(sequence(a, 300), sequence(b, 300));

  // The noise is what it says: zero mean, force_noise_std per axis, torque_noise_std on tau.
  SimulatedUserSettings loud;
  loud.force_noise_std = 2.0;
  loud.torque_noise_std = 0.5;
  const int n = 4000;
  const auto clean = sequence(quiet(), n);
  const auto noisy = sequence(loud, n);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = noisy[k] - clean[k];
    sum += d;
    sum_sq += d.cwiseProduct(d);
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d sd = (sum_sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  EXPECT_NEAR(mean.x(), 0.0, 0.15);
  EXPECT_NEAR(mean.y(), 0.0, 0.15);
  EXPECT_NEAR(sd.x(), 2.0, 0.1);
  EXPECT_NEAR(sd.y(), 2.0, 0.1);
  EXPECT_NEAR(sd.z(), 0.5, 0.03);
}

TEST(SimulatedUser, TheWrenchIsInTheBaseFrame) {
  // Walker turned 45 deg to the left, goal straight ahead in the world (+x). The sighted user
  // walks at cos(45 deg) of the push while turning (s_turn), so the world push is
  // 48 cos(45 deg) along +x: in the base frame (24, -24); the user turns the walker back with
  // K_theta (-pi / 4) = -7.85 N m.
  const WorldPose turned(0.0, 0.0, kPi / 4.0);
  auto user = SimulatedUser::sighted(quiet(), {Point2(5.0, 0.0)}, ClearanceAhead());
  user.wrench(kT0, turned, Input::Zero());
  const Wrench w = hold(user, kT0, kT0 + 5.0, turned);  // exp(-5 / 0.3) of the step left
  EXPECT_NEAR(w.x(), 0.5 * kRestPush, 1e-3);
  EXPECT_NEAR(w.y(), -0.5 * kRestPush, 1e-3);
  EXPECT_NEAR(w.z(), -10.0 * kPi / 4.0, 1e-3);

  // The walker's body velocity is rotated too: moving at the intention (world +x
  // 0.8 cos(45 deg) m/s, body (0.4, -0.4)) leaves only the feedforward D_ff |v_i| = 11.3 N.
  const Input at_intention(0.4, -0.4, 0.0);
  auto moving = SimulatedUser::sighted(quiet(), {Point2(50.0, 0.0)}, ClearanceAhead());
  moving.wrench(kT0, turned, at_intention);
  const Wrench m = hold(moving, kT0, kT0 + 5.0, turned, at_intention);
  EXPECT_NEAR(m.x(), 8.0, 1e-3);
  EXPECT_NEAR(m.y(), -8.0, 1e-3);
}

TEST(SimulatedUser, SightedUserTurnsBeforeWalking) {
  // s_turn = max(0, cos(heading error)): full speed when facing the waypoint, half at 60 deg,
  // none at 90 deg and beyond (the user only turns the walker).
  const auto speedFacing = [](double heading) {
    auto user = SimulatedUser::sighted(quiet(), {Point2(5.0, 0.0)}, ClearanceAhead());
    user.wrench(kT0, WorldPose(0.0, 0.0, heading), Input::Zero());
    return user.intendedVelocity().norm();
  };
  EXPECT_NEAR(speedFacing(0.0), 0.8, 1e-12);
  EXPECT_NEAR(speedFacing(kPi / 3.0), 0.4, 1e-12);
  EXPECT_NEAR(speedFacing(-kPi / 3.0), 0.4, 1e-12);
  EXPECT_NEAR(speedFacing(kPi / 2.0), 0.0, 1e-12);
  EXPECT_NEAR(speedFacing(kPi), 0.0, 1e-12);
  // Facing away it still turns toward the waypoint, with the torque limit.
  auto user = SimulatedUser::sighted(quiet(), {Point2(5.0, 0.0)}, ClearanceAhead());
  const WorldPose away(0.0, 0.0, 0.75 * kPi);
  user.wrench(kT0, away, Input::Zero());
  EXPECT_NEAR(hold(user, kT0, kT0 + 5.0, away).z(), -8.0, 1e-3);
}

TEST(SimulatedUser, BlindfoldedUserBlockedProbesSidewaysThenResumes) {
  // The walker does not move at all (held by an obstacle it cannot see).
  const WorldPose pose(0.0, 0.0, 0.0);
  auto user = SimulatedUser::blindfolded(quiet(), Point2(5.0, 0.0));
  user.wrench(kT0, pose, Input::Zero());
  Wrench w = hold(user, kT0, kT0 + 1.4, pose);
  EXPECT_EQ(user.mode(), Mode::kWalking);
  EXPECT_NEAR(w.y(), 0.0, 1e-9);
  EXPECT_GT(w.x(), 45.0);
  hold(user, kT0 + 1.4, kT0 + 1.6, pose);
  EXPECT_EQ(user.mode(), Mode::kProbing);  // blocked_time_s = 1.5 s
  EXPECT_EQ(user.probeCount(), 1);

  // One episode pushes steadily to one side (the first to the left) with probe_amplitude =
  // 0.5 m/s of lateral intention, i.e. up to (K_v + D_ff) 0.5 = 30 N of lateral target force at
  // rest, reached only partly: the intention changes at most F_max / m = 0.86 m/s^2 and the push
  // lags by tau_r. It never pushes to the other side within the episode.
  const double tp = kT0 + 1.5;
  double peak = 0.0;
  double t = kT0 + 1.6;
  for (; t < tp + 4.9; t += 0.01) {
    const double fy = user.wrench(t, pose, Input::Zero()).y();
    EXPECT_GE(fy, -1e-9) << "pushed right at " << t - tp << " s into a left episode";
    peak = std::max(peak, fy);
  }
  EXPECT_GT(peak, 0.6 * 30.0);
  EXPECT_LT(peak, 30.0 + 1e-6);
  // The forward push while probing: probe_forward_ratio v_pref (K_v + D_ff) = 14.4 N.
  EXPECT_NEAR(user.wrench(t, pose, Input::Zero()).x(), 14.4, 1.0);

  // After probe_duration_s = 5 s the user pushes toward B again, and probes again 1.5 s later.
  hold(user, t, tp + 5.0 + 1.2, pose);
  w = user.wrench(tp + 5.0 + 1.21, pose, Input::Zero());
  EXPECT_EQ(user.mode(), Mode::kWalking);
  // The last lateral intention (+0.5 m/s) takes 0.58 s to unwind, then the lag leaves
  // exp(-0.63 / 0.3) = 12 % of the ~25 N reached: a few newtons, dying out.
  EXPECT_NEAR(w.y(), 0.0, 4.0);
  EXPECT_GT(w.x(), 40.0);
  hold(user, tp + 5.0 + 1.21, tp + 5.0 + 1.6, pose);
  EXPECT_EQ(user.mode(), Mode::kProbing);
  EXPECT_EQ(user.probeCount(), 2);
  // The second episode goes to the right.
  const Wrench later = hold(user, tp + 5.0 + 1.6, tp + 5.0 + 3.5, pose);
  EXPECT_LT(later.y(), -10.0);
}

TEST(SimulatedUser, BlindfoldedUserBlockedBothWaysBacksOutTurningThenPushesAgain) {
  // The walker is held in a pocket: it moves in no direction. Probe 1 (left) starts at 1.5 s
  // and ends at 6.5 s; blocked again, probe 2 (right) runs 8.0 .. 13.0 s. Both failed (no
  // progress toward B), so at 13.0 s the user backs out for backup_duration_s = 3 s: the wish
  // is backup_speed = 0.3 m/s away from B and a heading 0.6 rad left of B's direction.
  const WorldPose pose(0.0, 0.0, 0.0);
  auto user = SimulatedUser::blindfolded(quiet(), Point2(5.0, 0.0));
  user.wrench(kT0, pose, Input::Zero());
  hold(user, kT0, kT0 + 12.9, pose);
  EXPECT_EQ(user.mode(), Mode::kProbing);
  EXPECT_EQ(user.probeCount(), 2);
  EXPECT_EQ(user.backupCount(), 0);
  hold(user, kT0 + 12.9, kT0 + 13.1, pose);
  EXPECT_EQ(user.mode(), Mode::kBackingUp);
  EXPECT_EQ(user.backupCount(), 1);
  // 2 s into it: the intention has turned to -0.3 m/s along x (0.86 m/s^2 at most), the push
  // is toward -x: at rest (K_v + D_ff) (-0.3) = -18 N, reached but for the lag; the torque
  // turns left: K_theta 0.6 = 6 N m.
  const Wrench back = hold(user, kT0 + 13.1, kT0 + 15.0, pose);
  EXPECT_LT(user.intendedVelocity().x(), -0.29);
  EXPECT_NEAR(user.intendedVelocity().y(), 0.0, 1e-9);
  EXPECT_LT(back.x(), -15.0);
  EXPECT_NEAR(back.z(), 6.0, 0.1);
  // After 3 s it pushes toward B again, and backs out the other way after the next two failed
  // probes.
  hold(user, kT0 + 15.0, kT0 + 16.1, pose);
  EXPECT_EQ(user.mode(), Mode::kWalking);
  hold(user, kT0 + 16.1, kT0 + 16.0 + 1.5 + 5.0 + 1.5 + 5.0 + 0.1, pose);
  EXPECT_EQ(user.mode(), Mode::kBackingUp);
  EXPECT_EQ(user.backupCount(), 2);
  EXPECT_NEAR(hold(user, kT0 + 29.1, kT0 + 31.0, pose).z(), -6.0, 0.1);
}

TEST(SimulatedUser, AProbeThatMakesProgressDoesNotCountAsFailed) {
  // Blocked, then each probe moves the walker 0.5 m toward B: no back-up ever.
  auto user = SimulatedUser::blindfolded(quiet(), Point2(20.0, 0.0));
  double x = 0.0;
  user.wrench(kT0, WorldPose(x, 0.0, 0.0), Input::Zero());
  for (int k = 1; k <= 4000; ++k) {
    const double t = kT0 + 0.01 * k;
    if (user.mode() == Mode::kProbing) x += 0.5 / 500.0;  // 0.5 m over a 5 s probe
    user.wrench(t, WorldPose(x, 0.0, 0.0), Input::Zero());
  }
  EXPECT_GE(user.probeCount(), 4);
  EXPECT_EQ(user.backupCount(), 0);
}

TEST(SimulatedUser, GaitRippleIsTheDocumentedSinusoidsInTheBaseFrame) {
  // At rest with no wish (goal reached) the wrench is the ripple alone: amplitude A along body
  // x at f, along body y at f / 2, whatever the heading.
  SimulatedUserSettings s = quiet();
  s.gait_force_amplitude = 2.0;
  s.gait_frequency_hz = 1.5;
  s.gait_phase_rad = 0.4;
  const WorldPose at_goal(3.0, 1.0, 1.1);
  auto user = SimulatedUser::blindfolded(s, Point2(3.0, 1.0));
  for (int k = 0; k < 50; ++k) {
    const double t = kT0 + 0.037 * k;
    const Wrench w = user.wrench(t, at_goal, Input::Zero());
    const double phase = 2.0 * kPi * 1.5 * t + 0.4;
    EXPECT_NEAR(w.x(), 2.0 * std::sin(phase), 1e-9) << "t " << t;
    EXPECT_NEAR(w.y(), 2.0 * std::sin(0.5 * phase), 1e-9) << "t " << t;
    EXPECT_NEAR(w.z(), 0.0, 1e-12);
  }
}

TEST(SimulatedUser, BlindfoldedUserWhoseWalkerFollowsNeverProbes) {
  auto user = SimulatedUser::blindfolded(quiet(), Point2(50.0, 0.0));
  const Input following(0.8, 0.0, 0.0);
  for (int k = 0; k <= 1000; ++k) {
    user.wrench(kT0 + 0.01 * k, WorldPose(0.008 * k, 0.0, 0.0), following);
  }
  EXPECT_EQ(user.mode(), Mode::kWalking);
  EXPECT_EQ(user.probeCount(), 0);
}

TEST(SimulatedUser, ReachingTheGoalLatchesAndTheWrenchGoesToZero) {
  auto user = SimulatedUser::blindfolded(quiet(), Point2(5.0, 0.0));
  user.wrench(kT0, WorldPose(0.0, 0.0, 0.0), Input::Zero());
  EXPECT_GT(hold(user, kT0, kT0 + 1.0, WorldPose(0.0, 0.0, 0.0)).x(), 40.0);
  // 0.2 m away: not yet (tolerance 0.15 m).
  user.wrench(kT0 + 1.01, WorldPose(4.8, 0.0, 0.0), Input::Zero());
  EXPECT_FALSE(user.reachedGoal());
  const WorldPose at_goal(4.9, 0.05, 0.1);  // 0.112 m away
  user.wrench(kT0 + 1.02, at_goal, Input::Zero());
  EXPECT_TRUE(user.reachedGoal());
  // A walker still rolling on is held back ...
  EXPECT_LT(hold(user, kT0 + 1.02, kT0 + 3.0, at_goal, Input(0.5, 0.0, 0.0)).x(), -15.0);
  // ... and at rest the user lets go.
  const Wrench rest = hold(user, kT0 + 3.0, kT0 + 6.0, at_goal);
  EXPECT_LT(rest.norm(), 1e-3);
  // Latched: drifting away does not make the user push again.
  EXPECT_LT(hold(user, kT0 + 6.0, kT0 + 7.0, WorldPose(4.0, 0.0, 0.0)).norm(), 1e-3);
  EXPECT_TRUE(user.reachedGoal());

  user.reset();
  EXPECT_FALSE(user.reachedGoal());
  EXPECT_NEAR(user.wrench(kT0, WorldPose::Zero(), Input::Zero()).norm(), 0.0, 1e-12);
  EXPECT_GT(hold(user, kT0, kT0 + 1.0, WorldPose::Zero()).x(), 40.0);
}

TEST(SimulatedUser, ResetReplaysTheSameNoise) {
  auto user = SimulatedUser::sighted(SimulatedUserSettings(), {Point2(5.0, 0.0)}, ClearanceAhead());
  std::vector<Wrench> first;
  std::vector<Wrench> second;
  for (int k = 0; k < 100; ++k) first.push_back(user.wrench(kT0 + 0.02 * k, WorldPose::Zero(),
                                                            Input::Zero()));
  user.reset();
  for (int k = 0; k < 100; ++k) second.push_back(user.wrench(kT0 + 0.02 * k, WorldPose::Zero(),
                                                             Input::Zero()));
  EXPECT_EQ(first, second);
}

TEST(SimulatedUser, SightedUserFollowsWaypointsAndSlowsNearTheLastOne) {
  const std::vector<Point2> path{Point2(2.0, 0.0), Point2(2.0, 2.0), Point2(4.0, 2.0)};
  auto user = SimulatedUser::sighted(quiet(), path, ClearanceAhead());
  user.wrench(kT0, WorldPose(0.0, 0.0, 0.0), Input::Zero());
  EXPECT_EQ(user.currentWaypoint(), 0u);
  EXPECT_TRUE(user.intendedVelocity().isApprox(Eigen::Vector2d(0.8, 0.0), 1e-12));
  EXPECT_GT(hold(user, kT0, kT0 + 2.0, WorldPose(0.0, 0.0, 0.0)).x(), 45.0);

  // 0.25 m short of the corner (tolerance 0.3 m): on to the next one, to the left. With the
  // walker already facing it, the push goes straight ahead in the base frame.
  const Eigen::Vector2d toward = path[1] - Point2(1.75, 0.0);
  const WorldPose corner(1.75, 0.0, std::atan2(toward.y(), toward.x()));
  user.wrench(kT0 + 2.01, corner, Input::Zero());
  EXPECT_EQ(user.currentWaypoint(), 1u);
  // The intention turns at F_max / m = 0.86 m/s^2 (1.3 s for this corner), then the lag.
  const Wrench w = hold(user, kT0 + 2.01, kT0 + 8.0, corner);
  EXPECT_NEAR(w.x(), kRestPush, 1e-3);
  EXPECT_NEAR(w.y(), 0.0, 1e-3);
  EXPECT_NEAR(w.z(), 0.0, 1e-3);

  // Not within tolerance: no switch.
  auto early = SimulatedUser::sighted(quiet(), path, ClearanceAhead());
  early.wrench(kT0, WorldPose(1.65, 0.0, 0.0), Input::Zero());
  EXPECT_EQ(early.currentWaypoint(), 0u);

  // 0.5 m of path left (slowdown_distance 1 m): half the preferred speed.
  auto last = SimulatedUser::sighted(quiet(), path, ClearanceAhead());
  last.wrench(kT0, WorldPose(2.0, 0.0, 0.0), Input::Zero());  // skips the first
  last.wrench(kT0 + 0.01, WorldPose(2.0, 1.9, 0.0), Input::Zero());
  EXPECT_EQ(last.currentWaypoint(), 2u);
  auto near_end = SimulatedUser::sighted(quiet(), {Point2(4.0, 2.0)}, ClearanceAhead());
  near_end.wrench(kT0, WorldPose(3.5, 2.0, 0.0), Input::Zero());
  EXPECT_TRUE(near_end.intendedVelocity().isApprox(Eigen::Vector2d(0.4, 0.0), 1e-12));
  EXPECT_FALSE(near_end.reachedGoal());
  near_end.wrench(kT0 + 0.01, WorldPose(3.9, 2.0, 0.0), Input::Zero());
  EXPECT_TRUE(near_end.reachedGoal());
}

TEST(SimulatedUser, SightedUserSlowsWhenTheClearanceAheadIsSmall) {
  double clearance = std::numeric_limits<double>::infinity();
  Eigen::Vector2d asked = Eigen::Vector2d::Zero();
  const ClearanceAhead sees = [&](const WorldPose&, const Eigen::Vector2d& direction) {
    asked = direction;
    return clearance;
  };
  const WorldPose pose(0.0, 0.0, kPi / 2.0);  // facing the waypoint
  const auto speedAt = [&](double c) {
    clearance = c;
    auto user = SimulatedUser::sighted(quiet(), {Point2(0.0, 5.0)}, sees);
    user.wrench(kT0, pose, Input::Zero());
    return user.intendedVelocity().norm();
  };
  EXPECT_NEAR(speedAt(std::numeric_limits<double>::infinity()), 0.8, 1e-12);
  EXPECT_TRUE(asked.isApprox(Eigen::Vector2d(0.0, 1.0), 1e-12));  // the walking direction
  EXPECT_NEAR(speedAt(1.5), 0.8, 1e-12);
  // Linear between clearance_stop 0.2 m and clearance_slow 1.0 m: 0.8 (0.5 - 0.2) / 0.8 = 0.3.
  EXPECT_NEAR(speedAt(0.5), 0.3, 1e-12);
  EXPECT_NEAR(speedAt(0.1), 0.0, 1e-12);
  EXPECT_NEAR(speedAt(std::nan("")), 0.0, 1e-12);

  // The push follows: after the delay 0.3 * 60 = 18 N instead of 48 N.
  clearance = 0.5;
  auto user = SimulatedUser::sighted(quiet(), {Point2(0.0, 5.0)}, sees);
  user.wrench(kT0, pose, Input::Zero());
  EXPECT_NEAR(hold(user, kT0, kT0 + 4.0, pose).x(), 18.0, 1e-3);
}

// The walker as a free admittance (paper Eq. (1), M = D = 20 per axis, in the base frame) moved
// with the body velocity; what the CB-MPC tracks when nothing is near.
struct FreeWalker {
  WorldPose pose;
  Input velocity = Input::Zero();
  void step(const Wrench& f, double dt) {
    velocity += (f - 20.0 * velocity) / 20.0 * dt;
    pose = PointWorld::advance(pose, velocity, dt);
  }
};

TEST(SimulatedUser, ClosedLoopReachesBInFreeSpaceWithinTheDerivedBound) {
  // With D_ff = D the walker settles at the intention (velocity gain G(0) = 1). The chain
  // (reaction tau_r, then M v' + D v = F with the stiffness K_v) is
  // G(s) = (K_v + D) / (tau_r M s^2 + (tau_r D + M) s + D + K_v): damping ratio 0.69, so the
  // speed overshoots v_pref by about 5 %, and it lags by -G'(0)/G(0) = (tau_r D + M) / (D + K_v)
  // = 0.433 s, lost once at the start of the cruise. In the approach (intention v_pref d / s once
  // slowdown_distance s is left) the lagging walker is faster than the decreasing intention, so
  // the exponential approach from s down to the tolerance is an upper bound:
  //   T_bound = (d_0 - s) / v_pref + 0.433 s + (s / v_pref) ln(s / tol)
  //           = 4.0 / 0.8 + 0.433 + 1.25 ln(1 / 0.15) = 7.80 s, plus 0.3 s for the heading
  //   start-up and the noise (measured: 6.9 s).
  const Point2 goal(5.0, 0.0);
  auto user = SimulatedUser::blindfolded(SimulatedUserSettings(), goal);
  FreeWalker walker{WorldPose(0.0, 0.0, 0.4)};
  const double dt = 0.01;
  double reached_at = -1.0;
  double top_speed = 0.0;
  for (int k = 0; k <= 2000 && reached_at < 0.0; ++k) {
    const double t = kT0 + k * dt;
    const Wrench f = user.wrench(t, walker.pose, walker.velocity);
    if (user.reachedGoal()) reached_at = t - kT0;
    walker.step(f, dt);
    top_speed = std::max(top_speed, walker.velocity.head<2>().norm());
  }
  const double bound = 4.0 / 0.8 + 1.25 * std::log(1.0 / 0.15) + 26.0 / 60.0 + 0.3;
  ASSERT_GT(reached_at, 0.0);
  EXPECT_LE(reached_at, bound);
  // Not faster than v_pref allows either (the step response overshoots by about 5 %).
  EXPECT_LE(top_speed, 1.1 * 0.8);
  EXPECT_GE(reached_at, (5.0 - 0.15) / (1.1 * 0.8));
  EXPECT_EQ(user.probeCount(), 0);
  EXPECT_NEAR(walker.pose.z(), 0.0, 0.1);  // turned toward B on the way
}

TEST(SimulatedUser, ClosedLoopSightedUserWalksTheCorridorWaypoints) {
  // A U-turn like the paper's corridor: 4 m out, 1.3 m across, 4 m back (9.3 m of path).
  const std::vector<Point2> path{Point2(4.0, 0.0), Point2(4.0, 1.3), Point2(0.0, 1.3)};
  auto user = SimulatedUser::sighted(SimulatedUserSettings(), path, ClearanceAhead());
  FreeWalker walker{WorldPose(0.0, 0.0, 0.0)};
  const double dt = 0.01;
  std::size_t visited = 0;
  double reached_at = -1.0;
  for (int k = 0; k <= 4000 && reached_at < 0.0; ++k) {
    const double t = kT0 + k * dt;
    const Wrench f = user.wrench(t, walker.pose, walker.velocity);
    EXPECT_GE(user.currentWaypoint(), visited);  // in order
    visited = user.currentWaypoint();
    if (user.reachedGoal()) reached_at = t - kT0;
    walker.step(f, dt);
  }
  ASSERT_GT(reached_at, 0.0);
  EXPECT_EQ(visited, 2u);
  // Cutting each corner by at most the waypoint tolerance, the path is no longer than 9.3 m;
  // the same cruise + lag + approach terms as above, plus the two 90 deg turns: the user turns
  // the walker before walking on (s_turn), with heading dynamics M theta'' + D theta' =
  // K_theta e of omega_n = 0.71 rad/s, zeta = 0.71, time constant 1 / (zeta omega_n) = 2 s;
  // a turn costs at most 1.5 time constants (measured: 17.8 s of a 19.2 s bound).
  EXPECT_LE(reached_at, 8.3 / 0.8 + 1.25 * std::log(1.0 / 0.15) + 26.0 / 60.0 + 2 * 3.0);
  EXPECT_NEAR(walker.pose.x(), 0.0, 0.15);
  EXPECT_NEAR(walker.pose.y(), 1.3, 0.15);
}

}  // namespace
