// Hand-computed checks of the forward-Euler omnidirectional kinematics (paper Eq. (2)):
//   x_{k+1} = x_k + T [c vx - s vy, s vx + c vy, omega],  c = cos(theta_k), s = sin(theta_k).
#include <gtest/gtest.h>

#include <cmath>

#include "finite_difference.h"
#include "iwander_cbmpc/core/kinematics.h"

using iwander_cbmpc::Input;
using iwander_cbmpc::InputSequence;
using iwander_cbmpc::State;
using iwander_cbmpc::StateTrajectory;

// cos(pi/2) is 6e-17, not 0, so hand values at quarter turns hold only to rounding.
constexpr double kTol = 1e-12;
const double kPi = std::acos(-1.0);

TEST(Kinematics, StraightLineFromRest) {
  // 1 m/s forward for 0.1 s at heading 0: 0.1 m along x, nothing else.
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(State::Zero(), Input(1.0, 0.0, 0.0), 0.1),
                  State(0.1, 0.0, 0.0), kTol);
}

TEST(Kinematics, StraightLineFromAnOffsetPose) {
  // The translation adds to the current position; the heading is kept.
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(State(2.0, -1.0, 0.0), Input(0.5, 0.0, 0.0), 0.2),
                  State(2.1, -1.0, 0.0), kTol);
}

TEST(Kinematics, PureRotationTurnsOnTheSpot) {
  // omega = 2 rad/s for 0.1 s: +0.2 rad, no translation at any heading.
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(State::Zero(), Input(0.0, 0.0, 2.0), 0.1),
                  State(0.0, 0.0, 0.2), kTol);
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(State(1.0, 2.0, 0.7), Input(0.0, 0.0, -1.0), 0.1),
                  State(1.0, 2.0, 0.6), kTol);
}

TEST(Kinematics, SidewaysMotionAtQuarterTurnHeading) {
  // Heading pi/2: body +y points along start-frame -x, body +x along start-frame +y.
  const State x(1.0, 2.0, kPi / 2.0);
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(x, Input(0.0, 0.5, 0.0), 0.1),
                  State(0.95, 2.0, kPi / 2.0), kTol);
  EXPECT_VEC_NEAR(iwander_cbmpc::propagate(x, Input(1.0, 0.0, 0.0), 0.1),
                  State(1.0, 2.1, kPi / 2.0), kTol);
}

TEST(Kinematics, StartFrameVelocityRotatesTheBodyVelocity) {
  // Heading pi (facing back): body (1, 2) is start-frame (-1, -2); omega passes through.
  EXPECT_VEC_NEAR(iwander_cbmpc::startFrameVelocity(State(5.0, 5.0, kPi), Input(1.0, 2.0, 0.3)),
                  State(-1.0, -2.0, 0.3), kTol);
  // Heading pi/6: c = sqrt(3)/2, s = 1/2; body (2, 0) -> (sqrt(3), 1).
  EXPECT_VEC_NEAR(
      iwander_cbmpc::startFrameVelocity(State(0.0, 0.0, kPi / 6.0), Input(2.0, 0.0, 0.0)),
      State(std::sqrt(3.0), 1.0, 0.0), kTol);
}

TEST(Kinematics, MixedTwoStepRolloutByHand) {
  // T = 0.5. Step 0 from heading 0: u0 = (1, 0, pi) moves 0.5 m along x and turns to pi/2
  // (Euler uses the heading at the START of the step, so the turn does not bend step 0).
  // Step 1 at heading pi/2: u1 = (1, 2, 0) is start-frame (c - 2s, s + 2c) = (-2, 1),
  // so x2 = (0.5 - 1, 0 + 0.5, pi/2).
  const InputSequence u = {Input(1.0, 0.0, kPi), Input(1.0, 2.0, 0.0)};
  StateTrajectory states;
  iwander_cbmpc::rollout(u, 0.5, states);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_VEC_NEAR(states[0], State(0.0, 0.0, 0.0), 0.0);
  EXPECT_VEC_NEAR(states[1], State(0.5, 0.0, kPi / 2.0), kTol);
  EXPECT_VEC_NEAR(states[2], State(-0.5, 0.5, kPi / 2.0), kTol);
}

TEST(Kinematics, RolloutStraightLineAccumulates) {
  // Five steps of 0.8 m/s at T = 0.1: x_k = 0.08 k.
  const InputSequence u(5, Input(0.8, 0.0, 0.0));
  StateTrajectory states;
  iwander_cbmpc::rollout(u, 0.1, states);
  ASSERT_EQ(states.size(), 6u);
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_VEC_NEAR(states[k], State(0.08 * static_cast<double>(k), 0.0, 0.0), kTol)
        << "k = " << k;
  }
}

TEST(Kinematics, RolloutOfFourQuarterTurnsClosesASquare) {
  // Move 1 m forward, then turn a quarter, four times (T = 1): the Euler path visits the
  // corners (1,0), (1,1), (0,1), (0,0) of a unit square. Inputs alternate translate / turn
  // so each translation happens at an exact multiple of pi/2.
  InputSequence u;
  for (int i = 0; i < 4; ++i) {
    u.push_back(Input(1.0, 0.0, 0.0));
    u.push_back(Input(0.0, 0.0, kPi / 2.0));
  }
  StateTrajectory states;
  iwander_cbmpc::rollout(u, 1.0, states);
  ASSERT_EQ(states.size(), 9u);
  EXPECT_VEC_NEAR(states[1], State(1.0, 0.0, 0.0), kTol);
  EXPECT_VEC_NEAR(states[3], State(1.0, 1.0, kPi / 2.0), kTol);
  EXPECT_VEC_NEAR(states[5], State(0.0, 1.0, kPi), kTol);
  EXPECT_VEC_NEAR(states[7], State(0.0, 0.0, 1.5 * kPi), kTol);
  EXPECT_VEC_NEAR(states[8], State(0.0, 0.0, 2.0 * kPi), kTol);
}

TEST(Kinematics, RolloutOfNoInputsIsTheStartPose) {
  StateTrajectory states(4, State::Constant(7.0));  // stale content must be replaced
  iwander_cbmpc::rollout({}, 0.1, states);
  ASSERT_EQ(states.size(), 1u);
  EXPECT_VEC_NEAR(states[0], State::Zero(), 0.0);
}

TEST(Kinematics, RolloutAgreesWithRepeatedPropagate) {
  // rollout() is defined as x_0 = 0 followed by propagate(); any drift between the two would
  // make the OCP's prediction differ from the simulator's.
  const InputSequence u = {Input(0.3, -0.2, 0.5), Input(-0.1, 0.4, -1.2), Input(0.9, 0.1, 0.2)};
  StateTrajectory states;
  iwander_cbmpc::rollout(u, 0.1, states);
  ASSERT_EQ(states.size(), 4u);
  State x = State::Zero();
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double c = std::cos(x.z());
    const double s = std::sin(x.z());
    x += 0.1 * State(c * u[k].x() - s * u[k].y(), s * u[k].x() + c * u[k].y(), u[k].z());
    EXPECT_VEC_NEAR(states[k + 1], x, kTol) << "k = " << k + 1;
  }
}
