// The braking fallback, simulated step by step: each command is fed back as the history of the
// next, as the controller does. The stop keeps the direction of the last command (u_k is a
// fraction of u_{-1}); the contract of braking.h, per channel:
//  - the velocity reaches exactly 0 in finitely many steps and stays there, never reversing;
//  - the acceleration a_k = (u_k - u_{k-1}) / T stays within the deceleration limit;
//  - it never adds speed: a running positive acceleration (along the motion) is cut at once,
//    the one step where the jerk limit yields; so the magnitude never grows;
//  - otherwise a_k changes by at most jerk * T per step: against the history's braking
//    a_{-1}, and also where the profile ends (a jump from -1 m/s^2 to 0 is a jerk like any
//    other, and the very lurch a jerk limit is there to prevent). On the first step this is
//    asked of every channel only when the history's running accelerations are in proportion
//    to the speeds (steady motion, a stop already under way); otherwise of the leader, the
//    channel that takes longest to stop, while the others are aligned onto its profile.
// Default limits: deceleration (1, 1, 2), jerk (4, 4, 8), T = 0.1 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "finite_difference.h"
#include "iwander_cbmpc/core/braking.h"

using iwander_cbmpc::BrakingSettings;
using iwander_cbmpc::Input;

constexpr double kStep = 0.1;
constexpr double kSlack = 1e-9;  // rounding in (u_k - u_{k-1}) / T
constexpr int kMaxSteps = 200;   // 20 s: far beyond any stop from walking speed
constexpr int kRestSteps = 20;   // how long "stays 0" is watched
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// u_{-2}, u_{-1}, then the commands u_0, u_1, ... until every channel has been 0 for
// kRestSteps steps (or kMaxSteps ran out).
static std::vector<Input> simulate(const BrakingSettings& b, const Input& previous,
                                   const Input& previous2) {
  std::vector<Input> u = {previous2, previous};
  int resting = 0;
  for (int k = 0; k < kMaxSteps && resting < kRestSteps; ++k) {
    const Input next = iwander_cbmpc::brakingCommand(b, u.back(), u[u.size() - 2], kStep);
    u.push_back(next);
    resting = next.isZero(0.0) ? resting + 1 : 0;
  }
  return u;
}

// Index into the simulated sequence of the first command u_0.
constexpr std::size_t kFirst = 2;

// The first step at which the channel is exactly 0 and stays so to the end; -1 if never.
static int stopStep(const std::vector<Input>& u, int d) {
  int stop = -1;
  for (std::size_t i = kFirst; i < u.size(); ++i) {
    if (u[i][d] != 0.0) stop = -1;
    else if (stop < 0) stop = static_cast<int>(i - kFirst);
  }
  return stop;
}

// Every breach of the contract on channel d, as text (empty when the profile is good).
static std::vector<std::string> breaches(const BrakingSettings& b, const std::vector<Input>& u,
                                         int d, bool check_first_jerk = true) {
  std::vector<std::string> out;
  const auto report = [&](std::size_t i, const std::string& what) {
    std::ostringstream os;
    os.precision(17);
    os << "channel " << d << " step " << static_cast<int>(i) - static_cast<int>(kFirst) << " (u "
       << u[i - 1][d] << " -> " << u[i][d] << "): " << what;
    out.push_back(os.str());
  };
  const double v0 = u[kFirst - 1][d];
  const double a_max = b.deceleration[d];
  const double j_max = b.jerk[d];
  double a_prev = (u[kFirst - 1][d] - u[kFirst - 2][d]) / kStep;
  if (a_prev * v0 > 0.0) a_prev = 0.0;  // speeding up: cut at once, the limit applies from 0
  for (std::size_t i = kFirst; i < u.size(); ++i) {
    const double a = (u[i][d] - u[i - 1][d]) / kStep;
    if (!std::isfinite(u[i][d])) report(i, "not finite");
    if (u[i][d] * v0 < 0.0) report(i, "reversed the direction of motion");
    if (std::abs(a) > a_max + kSlack) {
      report(i, "|a| = " + std::to_string(std::abs(a)) + " exceeds " + std::to_string(a_max));
    }
    const double jerk = std::abs(a - a_prev) / kStep;
    if (jerk > j_max + kSlack && (check_first_jerk || i > kFirst)) {
      report(i, "jerk " + std::to_string(jerk) + " exceeds " + std::to_string(j_max));
    }
    if (std::abs(u[i][d]) > std::abs(u[i - 1][d])) report(i, "speed grew");
    a_prev = a;
  }
  if (stopStep(u, d) < 0) out.push_back("channel " + std::to_string(d) + " never came to rest");
  return out;
}

static std::string firstFew(const std::vector<std::string>& lines) {
  std::string text;
  for (std::size_t i = 0; i < std::min<std::size_t>(lines.size(), 5); ++i) {
    text += "\n  " + lines[i];
  }
  if (lines.size() > 5) text += "\n  ... " + std::to_string(lines.size() - 5) + " more";
  return text;
}

static void expectContract(const BrakingSettings& b, const Input& previous,
                           const Input& previous2) {
  const std::vector<Input> u = simulate(b, previous, previous2);
  for (int d = 0; d < 3; ++d) {
    const auto found = breaches(b, u, d);
    EXPECT_TRUE(found.empty()) << "from u_-1 = " << previous.transpose()
                               << ", u_-2 = " << previous2.transpose() << firstFew(found);
  }
}

// Upper bound of the stopping time of channel d: ramp a non-negative initial acceleration a0
// down (a0 / J, gaining at most a0^2 / (2 J) of speed), ramp the brake up and down
// (a_max / J in total), brake the remaining speed at a_max, plus two periods of discretisation.
static double stopTimeBound(const BrakingSettings& b, double v, double a0, int d) {
  const double a_max = b.deceleration[d];
  const double j = b.jerk[d];
  const double a_up = std::max(a0, 0.0);
  return (std::abs(v) + a_up * a_up / (2.0 * j)) / a_max + a_up / j + a_max / j + 2.0 * kStep;
}

// Every u_k is s_k u_{-1} with 1 >= s_0 >= s_1 >= ... >= 0.
static void expectDirectionKept(const std::vector<Input>& u) {
  const Input& v = u[kFirst - 1];
  const int lead = static_cast<int>(std::distance(
      v.data(), std::max_element(v.data(), v.data() + 3,
                                 [](double x, double y) { return std::abs(x) < std::abs(y); })));
  double s_prev = 1.0;
  for (std::size_t i = kFirst; i < u.size(); ++i) {
    const double s = v[lead] != 0.0 ? u[i][lead] / v[lead] : 0.0;
    EXPECT_GE(s, 0.0) << "step " << i - kFirst;
    EXPECT_LE(s, s_prev + 1e-15) << "step " << i - kFirst;
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(u[i][d], s * v[d], 1e-12) << "step " << i - kFirst << " channel " << d;
    }
    s_prev = s;
  }
}

static void expectStopsInTime(const BrakingSettings& b, const Input& previous,
                              const Input& previous2) {
  const std::vector<Input> u = simulate(b, previous, previous2);
  for (int d = 0; d < 3; ++d) {
    const double a0 = (previous[d] - previous2[d]) / kStep * (previous[d] >= 0.0 ? 1.0 : -1.0);
    const int stop = stopStep(u, d);
    ASSERT_GE(stop, 0) << "channel " << d;
    // u_stop is the first zero command: the stop took (stop + 1) periods.
    EXPECT_LE((stop + 1) * kStep, stopTimeBound(b, previous[d], a0, d) + 1e-12)
        << "channel " << d << " from " << previous[d];
  }
}

// ---- the cases the controller meets -----------------------------------------------------------

TEST(Braking, ForwardAtOneMetrePerSecondSteady) {
  expectContract(BrakingSettings{}, Input(1.0, 0.0, 0.0), Input(1.0, 0.0, 0.0));
}

TEST(Braking, ForwardWhileAccelerating) {
  // a_{-1} = +0.5 m/s^2: cut at once, then the ordinary profile.
  expectContract(BrakingSettings{}, Input(0.8, 0.0, 0.0), Input(0.75, 0.0, 0.0));
}

TEST(Braking, RunningPositiveAccelerationIsCutAtOnceButNoFurther) {
  // From a_{-1} = +0.5 the first command does not add speed, and brakes by at most one jerk
  // step from the cut (a_0 >= -J T = -0.4 m/s^2, i.e. u_0 >= 0.76).
  const Input u0 = iwander_cbmpc::brakingCommand(BrakingSettings{}, Input(0.8, -0.8, 1.0),
                                                 Input(0.75, -0.75, 0.9), kStep);
  EXPECT_LE(u0.x(), 0.8);
  EXPECT_GE(u0.x(), 0.76 - 1e-12);
  EXPECT_GE(u0.y(), -0.8);
  EXPECT_LE(u0.y(), -0.76 + 1e-12);
  EXPECT_LE(u0.z(), 1.0);
  EXPECT_GE(u0.z(), 1.0 - 8.0 * kStep * kStep - 1e-12);
}

TEST(Braking, ForwardWhileAlreadyBraking) {
  // a_{-1} = -0.8 m/s^2: the profile must continue smoothly, not restart from 0.
  expectContract(BrakingSettings{}, Input(0.5, 0.0, 0.0), Input(0.58, 0.0, 0.0));
}

TEST(Braking, Backwards) {
  expectContract(BrakingSettings{}, Input(-0.6, 0.0, 0.0), Input(-0.6, 0.0, 0.0));
  expectContract(BrakingSettings{}, Input(-0.6, 0.0, 0.0), Input(-0.55, 0.0, 0.0));
}

TEST(Braking, Sideways) {
  expectContract(BrakingSettings{}, Input(0.0, 0.45, 0.0), Input(0.0, 0.45, 0.0));
}

TEST(Braking, Rotating) {
  expectContract(BrakingSettings{}, Input(0.0, 0.0, 1.2), Input(0.0, 0.0, 1.2));
  expectContract(BrakingSettings{}, Input(0.0, 0.0, -0.9), Input(0.0, 0.0, -0.8));
}

TEST(Braking, AllThreeChannelsAtOnce) {
  // Steady on every channel: the history is in proportion, the whole contract holds.
  expectContract(BrakingSettings{}, Input(0.7, -0.4, 0.9), Input(0.7, -0.4, 0.9));
  // y was slowing at 0.5 m/s^2, x and the turn were not: from step 1 on every channel keeps
  // its limits, and the leader x from the start.
  const BrakingSettings b;
  const std::vector<Input> u = simulate(b, Input(0.7, -0.4, 0.9), Input(0.68, -0.45, 0.9));
  for (int d = 0; d < 3; ++d) {
    const auto found = breaches(b, u, d, /*check_first_jerk=*/d == 0);
    EXPECT_TRUE(found.empty()) << firstFew(found);
  }
  expectDirectionKept(u);
}

TEST(Braking, KeepsTheDirectionOfASlideAndTurn) {
  // Under CPU starvation the walker touches an obstacle when braking breaks a slide and turn
  // apart: sliding sideways while turning. Braking per channel stopped the turn (2 rad/s^2) long before the
  // slide (1 m/s^2); scaled, the two fade together.
  const std::vector<Input> u =
      simulate(BrakingSettings{}, Input(0.05, 0.3, -0.3), Input(0.05, 0.3, -0.3));
  expectDirectionKept(u);
  EXPECT_EQ(stopStep(u, 1), stopStep(u, 2));
}

TEST(Braking, EverySpeedUpToTheInputLimit) {
  // Steady motion at 0.01 .. 1.00 m/s on x: the contract is not tied to round speeds.
  std::vector<std::string> found;
  int failing = 0;
  for (int i = 1; i <= 100; ++i) {
    const double v = 0.01 * i;
    const std::vector<Input> u = simulate(BrakingSettings{}, Input(v, 0.0, 0.0),
                                          Input(v, 0.0, 0.0));
    const auto b = breaches(BrakingSettings{}, u, 0);
    if (!b.empty()) {
      ++failing;
      found.push_back("v = " + std::to_string(v) + ": " + b.front());
    }
  }
  EXPECT_EQ(failing, 0) << "of 100 speeds" << firstFew(found);
}

// Whether a channel moving at `speed` with running acceleration `a` (along the motion) can
// still stop within the jerk limit at all. Releasing a braking a < 0 at once, a + da,
// a + 2 da, ..., still sheds T sum_{i>=1} (|a| - i da)^+; a history braking so hard that the
// remaining speed is less than that cannot be stopped by ANY profile without a jerk breach,
// so the contract is only asked of recoverable histories.
static bool recoverable(double speed, double a, double da) {
  double loss = 0.0;
  for (double r = -a - da; r > 0.0; r -= da) loss += r * kStep;
  return speed >= loss + 1e-9;
}

TEST(Braking, RandomProportionalHistoriesOnEveryChannel) {
  // Speeds up to 1.5 (m/s or rad/s) either way and any admissible running acceleration in
  // proportion to the speeds (steady, speeding up, or a stop under way): the full contract on
  // every channel, whatever the numbers.
  const BrakingSettings b;
  std::mt19937 rng(2024u);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<std::string> found;
  int failing = 0;
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Input previous;
    for (int d = 0; d < 3; ++d) previous[d] = 1.5 * uni(rng);
    double ratio_max = HUGE_VAL;  // |a_d| / |v_d| allowed on every channel
    for (int d = 0; d < 3; ++d) ratio_max = std::min(ratio_max, b.deceleration[d] / std::abs(previous[d]));
    const double ratio = ratio_max * uni(rng);  // < 0: speeding up, > 0: slowing down
    const Input previous2 = previous * (1.0 + ratio * kStep);
    const std::vector<Input> u = simulate(b, previous, previous2);
    bool all_recoverable = true;
    for (int d = 0; d < 3; ++d) {
      const double dir = previous[d] > 0.0 ? 1.0 : -1.0;
      const double a = dir * (previous[d] - previous2[d]) / kStep;
      all_recoverable = all_recoverable && recoverable(std::abs(previous[d]), a, b.jerk[d] * kStep);
    }
    if (!all_recoverable) continue;
    for (int d = 0; d < 3; ++d) {
      ++checked;
      const auto breach = breaches(b, u, d);
      if (!breach.empty()) {
        ++failing;
        std::ostringstream os;
        os.precision(17);
        os << "u_-1 = " << previous.transpose() << ", u_-2 = " << previous2.transpose() << ": "
           << breach.front();
        found.push_back(os.str());
      }
    }
    expectDirectionKept(u);
  }
  EXPECT_GT(checked, 600);  // only a few slow, hard-braking histories are unrecoverable
  EXPECT_EQ(failing, 0) << "of " << checked << " channel profiles" << firstFew(found);
}

TEST(Braking, RandomHistoriesOnEveryChannel) {
  // Any admissible running acceleration per channel, out of proportion: every channel keeps
  // its deceleration limit, never speeds up or reverses, and keeps its jerk limit from the
  // second step on; the direction of u_{-1} is kept throughout.
  const BrakingSettings b;
  std::mt19937 rng(2025u);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<std::string> found;
  int failing = 0;
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Input previous;
    Input previous2;
    for (int d = 0; d < 3; ++d) {
      previous[d] = 1.5 * uni(rng);
      previous2[d] = previous[d] - b.deceleration[d] * uni(rng) * kStep;
    }
    const std::vector<Input> u = simulate(b, previous, previous2);
    for (int d = 0; d < 3; ++d) {
      ++checked;
      const auto breach = breaches(b, u, d, /*check_first_jerk=*/false);
      if (!breach.empty()) {
        ++failing;
        std::ostringstream os;
        os.precision(17);
        os << "u_-1 = " << previous.transpose() << ", u_-2 = " << previous2.transpose() << ": "
           << breach.front();
        found.push_back(os.str());
      }
    }
    expectDirectionKept(u);
  }
  EXPECT_EQ(failing, 0) << "of " << checked << " channel profiles" << firstFew(found);
}

// ---- stopping time ----------------------------------------------------------------------------

TEST(Braking, StopsFromOneMetrePerSecondWithinTheLimitDerivedBound) {
  // 1 m/s at a_max = 1, J = 4: ramp 0.25 s + 0.75 s at a_max + ramp 0.25 s = 1.25 s for the
  // continuous profile; the bound allows 1.45 s.
  expectStopsInTime(BrakingSettings{}, Input(1.0, 0.0, 0.0), Input(1.0, 0.0, 0.0));
  const std::vector<Input> u =
      simulate(BrakingSettings{}, Input(1.0, 0.0, 0.0), Input(1.0, 0.0, 0.0));
  // Not faster than the limits allow either: 1 m/s at 1 m/s^2 takes at least 1 s.
  EXPECT_GE((stopStep(u, 0) + 1) * kStep, 1.0 - 1e-12);
}

TEST(Braking, StopsInTimeFromTheOtherCases) {
  expectStopsInTime(BrakingSettings{}, Input(0.8, 0.0, 0.0), Input(0.75, 0.0, 0.0));
  expectStopsInTime(BrakingSettings{}, Input(-0.6, 0.0, 0.0), Input(-0.6, 0.0, 0.0));
  expectStopsInTime(BrakingSettings{}, Input(0.0, 0.0, 1.2), Input(0.0, 0.0, 1.2));
}

TEST(Braking, AllChannelsStopTogetherWithinTheScaledBound) {
  // (0.7, -0.4, 0.9): the scaled stop's limits are the tightest per unit speed, deceleration
  // min(1/0.7, 1/0.4, 2/0.9) = 1.43 /s and jerk min(4/0.7, 4/0.4, 8/0.9) = 5.71 /s^2, from
  // the leader x (0.7 s to stop at its limit, against 0.4 s and 0.45 s), which runs steady:
  // the bound of a unit speed under those limits is the bound of every channel.
  const BrakingSettings b;
  const Input previous(0.7, -0.4, 0.9);
  const std::vector<Input> u = simulate(b, previous, Input(0.68, -0.45, 0.9));
  const int stop = stopStep(u, 0);
  ASSERT_GE(stop, 0);
  EXPECT_EQ(stopStep(u, 1), stop);
  EXPECT_EQ(stopStep(u, 2), stop);
  BrakingSettings scaled;
  scaled.deceleration = Input::Constant(1.0 / 0.7);
  scaled.jerk = Input::Constant(4.0 / 0.7);
  EXPECT_LE((stop + 1) * kStep, stopTimeBound(scaled, 1.0, 0.0, 0) + 1e-12);
  expectDirectionKept(u);
}

// ---- degenerate histories ---------------------------------------------------------------------

TEST(Braking, AtRestStaysAtRest) {
  EXPECT_VEC_NEAR(iwander_cbmpc::brakingCommand(BrakingSettings{}, Input::Zero(), Input::Zero(),
                                                kStep),
                  Input::Zero(), 0.0);
  // Just stopped: the previous-but-one command does not restart the motion.
  EXPECT_VEC_NEAR(iwander_cbmpc::brakingCommand(BrakingSettings{}, Input::Zero(),
                                                Input(0.05, -0.05, 0.1), kStep),
                  Input::Zero(), 0.0);
}

TEST(Braking, NaNLastCommandGivesZero) {
  // A channel whose last command is unknown is stopped; the others brake normally.
  const Input out = iwander_cbmpc::brakingCommand(BrakingSettings{}, Input(kNaN, 0.5, kNaN),
                                                  Input(0.5, 0.5, 0.2), kStep);
  EXPECT_EQ(out.x(), 0.0);
  EXPECT_EQ(out.z(), 0.0);
  EXPECT_GT(out.y(), 0.0);
  EXPECT_LT(out.y(), 0.5);
  const Input all_nan = iwander_cbmpc::brakingCommand(BrakingSettings{}, Input::Constant(kNaN),
                                                      Input::Constant(kNaN), kStep);
  EXPECT_VEC_NEAR(all_nan, Input::Zero(), 0.0);
}

TEST(Braking, NaNPreviousButOneStillBrakesSafely) {
  // Without a_{-1} the brake cannot know the running acceleration; whatever it assumes, the
  // command must stay finite, must not speed up or reverse, and must respect a_max.
  const BrakingSettings b;
  const Input out = iwander_cbmpc::brakingCommand(b, Input(0.6, -0.6, 1.0),
                                                  Input(kNaN, kNaN, kNaN), kStep);
  ASSERT_TRUE(out.allFinite()) << out.transpose();
  EXPECT_GE(out.x(), 0.0);
  EXPECT_LE(out.x(), 0.6);
  EXPECT_LE(out.y(), 0.0);
  EXPECT_GE(out.y(), -0.6);
  EXPECT_GE(out.z(), 0.0);
  EXPECT_LE(out.z(), 1.0);
  EXPECT_LE(std::abs(out.x() - 0.6) / kStep, b.deceleration.x() + kSlack);
  EXPECT_LE(std::abs(out.z() - 1.0) / kStep, b.deceleration.z() + kSlack);
}

TEST(Braking, InfiniteLastCommandGivesZero) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_VEC_NEAR(iwander_cbmpc::brakingCommand(BrakingSettings{}, Input(inf, -inf, 0.0),
                                                Input::Zero(), kStep),
                  Input::Zero(), 0.0);
}

// A tiny but valid jerk limit: a term-by-term release-loss sum runs |a| / (jerk T) terms,
// and forever once jerk T falls below the rounding step of |a| (braking_jerk = 1e-20 while the walker already slowed down at the deceleration
// limit). Each call must return, and its command must still brake: no reversal, no
// growth, |a| within the deceleration limit. (The jerk limit itself cannot hold here: a walker
// braking at 1 m/s^2 cannot ease off at 1e-20 m/s^3 before it stops.)
TEST(Braking, TinyJerkLimitReturnsAtOnceAndStillBrakes) {
  const Input previous(0.2, -0.2, 0.3);
  const Input previous2(0.5, -0.5, 0.6);  // slowing down hard already
  for (const double jerk : {1e-6, 1e-9, 1e-20, 5e-324}) {
    BrakingSettings b;
    b.jerk = Input::Constant(jerk);
    // Returning at all is the first check (the bug hung here; CTest's timeout catches that).
    const Input next = iwander_cbmpc::brakingCommand(b, previous, previous2, kStep);
    for (int d = 0; d < 3; ++d) {
      EXPECT_TRUE(std::isfinite(next[d])) << "jerk " << jerk << " channel " << d;
      EXPECT_GE(next[d] * previous[d], 0.0) << "jerk " << jerk << " channel " << d;
      EXPECT_LE(std::abs(next[d]), std::abs(previous[d])) << "jerk " << jerk << " channel " << d;
      EXPECT_LE(std::abs(next[d] - previous[d]) / kStep, b.deceleration[d] + kSlack)
          << "jerk " << jerk << " channel " << d;
    }
  }
}
