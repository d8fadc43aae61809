// Checks of the simulated omnidirectional base: acceleration limits, the Euler kinematics of
// core::propagate, stopping at obstacles without passing through, and collision counting.
#include <gtest/gtest.h>

#include <cmath>

#include "iwander_cbmpc/core/kinematics.h"
#include "iwander_cbmpc/sim/omni_base.h"

using iwander_cbmpc::FootprintSettings;
using iwander_cbmpc::Input;
using iwander_cbmpc::Point2;
using iwander_cbmpc::State;
using iwander_cbmpc::sim::OmniBase;
using iwander_cbmpc::sim::OmniBaseSettings;
using iwander_cbmpc::sim::World;
using iwander_cbmpc::sim::WorldPose;

namespace {

const FootprintSettings kFootprint;  // a = 0.45, b = 0.40
constexpr double kT = 0.1;
constexpr double kStart = 12.5;  // a non-zero start time catches time bookkeeping slips

OmniBaseSettings unconstrained() {
  OmniBaseSettings s;
  s.acceleration_limit = Eigen::Vector3d::Constant(1e9);
  return s;
}

// A thin wall across the path at x = 1.0: the front face (x + 0.45) meets it at x = 0.55.
World wallAhead() {
  World w;
  w.addCircle(Point2(-5.0, 5.0), 0.1);  // obstacle 0, far away: the wall is obstacle 1
  w.addWall(Point2(1.0, -2.0), Point2(1.0, 2.0));
  return w;
}

}  // namespace

TEST(OmniBase, UnconstrainedEqualsCorePropagate) {
  OmniBase base(unconstrained(), kFootprint, WorldPose(1.0, -2.0, 0.3), kStart);
  State expected(1.0, -2.0, 0.3);
  const Input commands[] = {Input(0.5, 0.2, 0.8), Input(-0.3, 0.6, -1.2), Input(1.0, 0.0, 0.0),
                            Input(0.0, 0.0, 1.5)};
  for (const Input& u : commands) {
    EXPECT_FALSE(base.step(World(), u, kT));
    expected = iwander_cbmpc::propagate(expected, u, kT);
    EXPECT_NEAR((base.pose() - expected).norm(), 0.0, 1e-15);
    EXPECT_EQ(base.velocity(), u);
  }
  EXPECT_NEAR(base.time(), kStart + 0.4, 1e-12);
  EXPECT_TRUE(base.collisions().empty());
}

TEST(OmniBase, AccelerationLimitsPerChannel) {
  OmniBaseSettings s;
  s.acceleration_limit = Eigen::Vector3d(1.0, 2.0, 4.0);
  OmniBase base(s, kFootprint, WorldPose::Zero(), kStart);
  const Input command(1.0, -1.0, 3.0);
  // Step 1: the velocity changes by A T = (0.1, 0.2, 0.4) toward the command, then moves.
  base.step(World(), command, kT);
  EXPECT_NEAR((base.velocity() - Input(0.1, -0.2, 0.4)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((base.pose() - iwander_cbmpc::propagate(State::Zero(), Input(0.1, -0.2, 0.4), kT))
                  .norm(), 0.0, 1e-15);
  Input previous = base.velocity();
  for (int k = 2; k <= 12; ++k) {
    base.step(World(), command, kT);
    const Input change = base.velocity() - previous;
    EXPECT_LE(std::abs(change.x()), 0.1 + 1e-12);
    EXPECT_LE(std::abs(change.y()), 0.2 + 1e-12);
    EXPECT_LE(std::abs(change.z()), 0.4 + 1e-12);
    previous = base.velocity();
  }
  // vx reaches 1 after 10 steps, vy -1 after 5, omega 3 after 7.5 (so 8) steps; none overshoots.
  EXPECT_NEAR((base.velocity() - command).norm(), 0.0, 1e-12);
  // Braking obeys the same limits: one step toward zero.
  base.step(World(), Input::Zero(), kT);
  EXPECT_NEAR((base.velocity() - Input(0.9, -0.8, 2.6)).norm(), 0.0, 1e-12);
}

TEST(OmniBase, StopsAtTheWallWithoutPassingThrough) {
  OmniBase base(unconstrained(), kFootprint, WorldPose::Zero(), kStart);
  const World w = wallAhead();
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(base.step(w, Input(1.0, 0.0, 0.0), kT));
  EXPECT_NEAR(base.pose().x(), 0.5, 1e-12);
  // Step 6 would put the front face at 1.05: the base stops at contact (x = 0.55, t + 0.05).
  EXPECT_TRUE(base.step(w, Input(1.0, 0.0, 0.0), kT));
  EXPECT_NEAR(base.pose().x(), 0.55, 1e-6);
  EXPECT_LT(base.pose().x(), 0.55);
  EXPECT_EQ(base.velocity(), Input::Zero());
  EXPECT_FALSE(w.collides(base.pose(), kFootprint));
  for (int k = 0; k < 30; ++k) {
    EXPECT_TRUE(base.step(w, Input(1.0, 0.0, 0.0), kT));
    EXPECT_LT(base.pose().x(), 0.55);
  }
  ASSERT_EQ(base.collisions().size(), 1u);
  EXPECT_NEAR(base.collisions()[0].time_s, kStart + 0.55, 1e-6);
  EXPECT_NEAR(base.collisions()[0].pose.x(), 0.55, 1e-6);
  EXPECT_EQ(base.collisions()[0].obstacle, 1);
  EXPECT_TRUE(base.inContact());
}

TEST(OmniBase, AFastMoveCannotJumpAThinWall) {
  // 20 m/s for 0.1 s is a 2 m move: its end pose (x = 2) is clear of the wall at x = 1.
  OmniBase base(unconstrained(), kFootprint, WorldPose::Zero(), kStart);
  const World w = wallAhead();
  EXPECT_FALSE(w.collides(WorldPose(2.0, 0.0, 0.0), kFootprint));
  EXPECT_TRUE(base.step(w, Input(20.0, 0.0, 0.0), kT));
  EXPECT_NEAR(base.pose().x(), 0.55, 1e-6);
  EXPECT_LT(base.pose().x(), 0.55);
  EXPECT_EQ(base.collisions().size(), 1u);
}

TEST(OmniBase, RotationIntoAWallIsBlockedToo) {
  // Turning on the spot 0.05 m from a wall: the corner (a, -b), at angle -phi, phi =
  // atan2(b, a), reaches x = 0.5 when hypot(a, b) cos(theta - phi) = 0.5.
  const double contact = std::atan2(0.40, 0.45) - std::acos(0.5 / std::hypot(0.45, 0.40));
  World w;
  w.addWall(Point2(0.5, -2.0), Point2(0.5, 2.0));
  OmniBase base(unconstrained(), kFootprint, WorldPose::Zero(), kStart);
  EXPECT_TRUE(base.step(w, Input(0.0, 0.0, 2.0), kT));  // would turn 0.2 rad
  EXPECT_NEAR(base.pose().z(), contact, 1e-6);           // 0.1355 rad
  EXPECT_LT(base.pose().z(), contact);
  EXPECT_NEAR(base.pose().head<2>().norm(), 0.0, 1e-15);
  EXPECT_FALSE(w.collides(base.pose(), kFootprint));
  EXPECT_NEAR(w.clearance(base.pose(), kFootprint), 0.0, 1e-6);
}

TEST(OmniBase, OneCollisionEventPerNewContact) {
  OmniBase base(unconstrained(), kFootprint, WorldPose(0.4, 0.0, 0.0), kStart);
  const World w = wallAhead();
  for (int k = 0; k < 10; ++k) base.step(w, Input(1.0, 0.0, 0.0), kT);  // pushes for 0.85 s
  EXPECT_EQ(base.collisions().size(), 1u);
  // Sliding along the wall while pressing on it is the same contact.
  for (int k = 0; k < 5; ++k) base.step(w, Input(0.2, 0.5, 0.0), kT);
  EXPECT_EQ(base.collisions().size(), 1u);
  // Backing off 0.05 m (beyond the 0.01 m release) ends it; pushing again is a new one.
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(base.step(w, Input(-0.1, 0.0, 0.0), kT));
  EXPECT_FALSE(base.inContact());
  for (int k = 0; k < 10; ++k) base.step(w, Input(1.0, 0.0, 0.0), kT);
  ASSERT_EQ(base.collisions().size(), 2u);
  EXPECT_GT(base.collisions()[1].time_s, base.collisions()[0].time_s + 1.0);
}

TEST(OmniBase, SlidesAlongAWallItIsPushedAgainst) {
  OmniBase base(unconstrained(), kFootprint, WorldPose(0.5, 0.0, 0.0), kStart);
  const World w = wallAhead();
  // Forward-left at (1, 0.5): the front face meets the wall after 0.05 s (x = 0.55); for the
  // other 0.05 s the base keeps vy (vx would push into the wall): y = 0.05 + 0.025.
  EXPECT_TRUE(base.step(w, Input(1.0, 0.5, 0.0), kT));
  EXPECT_NEAR(base.pose().x(), 0.55, 1e-6);
  EXPECT_LT(base.pose().x(), 0.55);
  EXPECT_NEAR(base.pose().y(), 0.05, 1e-6);
  EXPECT_EQ(base.velocity(), Input(0.0, 0.5, 0.0));
  ASSERT_EQ(base.collisions().size(), 1u);
  EXPECT_NEAR(base.collisions()[0].pose.y(), 0.025, 1e-6);  // where it met the wall
  // Pressing on: 0.5 m/s along the wall each step, never through it, one contact.
  for (int k = 0; k < 10; ++k) {
    EXPECT_TRUE(base.step(w, Input(1.0, 0.5, 0.0), kT));
    EXPECT_LT(base.pose().x(), 0.55);
    EXPECT_FALSE(w.collides(base.pose(), kFootprint));
  }
  EXPECT_NEAR(base.pose().y(), 0.55, 1e-6);
  EXPECT_EQ(base.collisions().size(), 1u);

  // Without sliding the same push sticks at the contact point.
  OmniBaseSettings sticky = unconstrained();
  sticky.slide_on_contact = false;
  OmniBase stuck(sticky, kFootprint, WorldPose(0.5, 0.0, 0.0), kStart);
  for (int k = 0; k < 5; ++k) stuck.step(w, Input(1.0, 0.5, 0.0), kT);
  EXPECT_NEAR(stuck.pose().y(), 0.025, 1e-6);
  EXPECT_EQ(stuck.velocity(), Input::Zero());
}

TEST(OmniBase, NoBisectionRejectsTheWholeMove) {
  OmniBaseSettings s = unconstrained();
  s.contact_bisection_steps = 0;
  OmniBase base(s, kFootprint, WorldPose::Zero(), kStart);
  const World w = wallAhead();
  for (int k = 0; k < 5; ++k) base.step(w, Input(1.0, 0.0, 0.0), kT);
  EXPECT_TRUE(base.step(w, Input(1.0, 0.0, 0.0), kT));
  EXPECT_NEAR(base.pose().x(), 0.5, 1e-12);  // stays where the step began
  EXPECT_NEAR(base.collisions().at(0).time_s, kStart + 0.5, 1e-12);
}

TEST(OmniBase, InvalidSettingsAndSteps) {
  OmniBaseSettings s;
  s.acceleration_limit.y() = 0.0;
  EXPECT_THROW(OmniBase(s, kFootprint, WorldPose::Zero()), std::invalid_argument);
  OmniBase base(OmniBaseSettings{}, kFootprint, WorldPose::Zero());
  EXPECT_THROW(base.step(World(), Input::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(base.step(World(), Input(std::nan(""), 0, 0), kT), std::invalid_argument);
}
