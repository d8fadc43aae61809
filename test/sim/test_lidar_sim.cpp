// Checks of the simulated LiDAR against hand-computed ranges: beam layout, REP 117 values,
// noise and dropout statistics, reproducibility, and the user's legs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <utility>
#include <limits>

#include "iwander_cbmpc/sim/lidar_sim.h"

using iwander_cbmpc::Point2;
using iwander_cbmpc::perception::LaserScan;
using iwander_cbmpc::sim::LegModel;
using iwander_cbmpc::sim::LidarSim;
using iwander_cbmpc::sim::LidarSimSettings;
using iwander_cbmpc::sim::World;
using iwander_cbmpc::sim::WorldPose;

namespace {

const double kPi = std::acos(-1.0);
const LegModel kNoLegs{false, Point2::Zero(), Point2::Zero(), 0.06};

LidarSimSettings exact(LidarSimSettings s) {
  s.range_noise_sigma = 0.0;
  s.dropout_probability = 0.0;
  return s;
}

// A wall across the walker's path at x = x_wall, long enough for every forward beam.
World wallAt(double x_wall) {
  World w;
  w.addWall(Point2(x_wall, -50.0), Point2(x_wall, 50.0));
  return w;
}

// Beam i of the front-right LiDAR points at base angle -pi/2 + (-pi/2 + i * 0.25 deg):
// i = 720 is straight ahead, i = 540 is 45 deg right, i = 900 is 45 deg left.
constexpr int kAhead = 720;

}  // namespace

TEST(LidarSim, BeamLayoutIsThePapers) {
  LidarSim lidar(iwander_cbmpc::sim::frontRightLidar(), 1);
  EXPECT_EQ(lidar.beamCount(), 1081);
  const LaserScan scan = lidar.scan(World(), WorldPose::Zero(), kNoLegs, 12.5);
  ASSERT_EQ(scan.ranges.size(), 1081u);
  EXPECT_TRUE(scan.intensities.empty());
  EXPECT_NEAR(scan.angle_min, -kPi / 2.0, 1e-15);
  EXPECT_NEAR(scan.angle_max, kPi, 1e-12);
  EXPECT_NEAR(scan.angle_increment, 0.25 * kPi / 180.0, 1e-15);
  EXPECT_EQ(scan.range_max, 5.0);
  EXPECT_EQ(scan.scan_time, 0.025);
  EXPECT_EQ(scan.stamp_s, 12.5);
  const LidarSimSettings rear = iwander_cbmpc::sim::rearLeftLidar();
  EXPECT_EQ(rear.mount.x, -0.45);
  EXPECT_EQ(rear.mount.y, 0.40);
  EXPECT_EQ(rear.mount.z, 0.30);
  EXPECT_NEAR(rear.mount.yaw, kPi / 2.0, 1e-15);
}

TEST(LidarSim, WallAtAKnownDistanceByHand) {
  // Sensor at (0.45, -0.40); wall at x = 2.45: 2.0 m ahead, 2 sqrt(2) m at +-45 deg.
  LidarSim lidar(exact(iwander_cbmpc::sim::frontRightLidar()), 1);
  const LaserScan scan = lidar.scan(wallAt(2.45), WorldPose::Zero(), kNoLegs, 0.0);
  EXPECT_NEAR(scan.ranges[kAhead], 2.0, 1e-6);
  EXPECT_NEAR(scan.ranges[540], 2.0 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(scan.ranges[900], 2.0 * std::sqrt(2.0), 1e-6);
  // Beam 0 points straight back (base angle -pi): away from the wall.
  EXPECT_EQ(scan.ranges[0], std::numeric_limits<float>::infinity());
  // acos(2 / 5) = 66.42 deg off the axis is where the wall leaves the 5 m range.
  const int edge = static_cast<int>(std::acos(0.4) / (0.25 * kPi / 180.0));
  EXPECT_TRUE(std::isfinite(scan.ranges[kAhead + edge - 1]));
  EXPECT_EQ(scan.ranges[kAhead + edge + 2], std::numeric_limits<float>::infinity());
}

TEST(LidarSim, MovesWithTheWalkerPose) {
  // Walker at (1, 2) facing +y: the front-right mount is at (1.4, 2.45), its forward beam +y.
  World w;
  w.addWall(Point2(-50, 4.45), Point2(50, 4.45));
  LidarSim lidar(exact(iwander_cbmpc::sim::frontRightLidar()), 1);
  const LaserScan scan = lidar.scan(w, WorldPose(1.0, 2.0, kPi / 2.0), kNoLegs, 0.0);
  EXPECT_NEAR(scan.ranges[kAhead], 2.0, 1e-6);
  // The rear-left mount is at (0.6, 1.55); its beam 0 (sensor angle -pi/2, base angle 0) looks
  // along the walker's forward direction, world +y: 4.45 - 1.55 m.
  LidarSim rear(exact(iwander_cbmpc::sim::rearLeftLidar()), 1);
  const LaserScan back = rear.scan(w, WorldPose(1.0, 2.0, kPi / 2.0), kNoLegs, 0.0);
  EXPECT_NEAR(back.ranges[0], 2.9, 1e-6);
}

TEST(LidarSim, TooCloseIsMinusInfinityNothingIsPlusInfinity) {
  LidarSim lidar(exact(iwander_cbmpc::sim::frontRightLidar()), 1);
  const LaserScan close = lidar.scan(wallAt(0.45 + 0.03), WorldPose::Zero(), kNoLegs, 0.0);
  EXPECT_EQ(close.ranges[kAhead], -std::numeric_limits<float>::infinity());  // 0.03 < 0.06
  const LaserScan far = lidar.scan(wallAt(0.45 + 6.0), WorldPose::Zero(), kNoLegs, 0.0);
  EXPECT_EQ(far.ranges[kAhead], std::numeric_limits<float>::infinity());  // 6 m > 5 m
  const LaserScan edge = lidar.scan(wallAt(0.45 + 4.99), WorldPose::Zero(), kNoLegs, 0.0);
  EXPECT_NEAR(edge.ranges[kAhead], 4.99, 1e-6);  // just inside range_max: a return
  for (float r : lidar.scan(World(), WorldPose::Zero(), kNoLegs, 0.0).ranges) {
    EXPECT_EQ(r, std::numeric_limits<float>::infinity());
  }
}

TEST(LidarSim, DropoutRateMatchesTheProbability) {
  LidarSimSettings s = exact(iwander_cbmpc::sim::frontRightLidar());
  s.dropout_probability = 0.2;
  LidarSim lidar(s, 7);
  const World w = wallAt(2.45);
  int nan = 0;
  int total = 0;
  for (int k = 0; k < 20; ++k) {
    for (float r : lidar.scan(w, WorldPose::Zero(), kNoLegs, 0.0).ranges) {
      nan += std::isnan(r) ? 1 : 0;
      ++total;
    }
  }
  // 21620 beams: the standard deviation of the rate is sqrt(0.2 * 0.8 / 21620) = 0.0027.
  EXPECT_NEAR(static_cast<double>(nan) / total, 0.2, 4 * 0.0027);
}

TEST(LidarSim, NoiseStandardDeviationMatchesSigma) {
  LidarSimSettings s = iwander_cbmpc::sim::frontRightLidar();
  s.range_noise_sigma = 0.02;
  LidarSim lidar(s, 3);
  const World w = wallAt(2.45);
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 10; ++k) {
    const LaserScan scan = lidar.scan(w, WorldPose::Zero(), kNoLegs, 0.0);
    for (int i = 0; i < lidar.beamCount(); ++i) {
      const double truth = lidar.trueRange(w, WorldPose::Zero(), kNoLegs, i);
      if (!std::isfinite(truth) || truth > 4.8) continue;  // clear of the range_max clamp
      const double e = scan.ranges[static_cast<std::size_t>(i)] - truth;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 4000);
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.001);  // the std of the estimate is 0.02 / sqrt(2 n) < 2.2e-4
}

TEST(LidarSim, SameSeedSameScan) {
  LidarSimSettings s = iwander_cbmpc::sim::frontRightLidar();
  s.dropout_probability = 0.1;
  const World w = wallAt(2.45);
  LidarSim a(s, 42);
  LidarSim b(s, 42);
  LidarSim c(s, 43);
  const LaserScan sa = a.scan(w, WorldPose::Zero(), kNoLegs, 0.0);
  const LaserScan sb = b.scan(w, WorldPose::Zero(), kNoLegs, 0.0);
  const LaserScan sc = c.scan(w, WorldPose::Zero(), kNoLegs, 0.0);
  const std::size_t bytes = sa.ranges.size() * sizeof(float);
  EXPECT_EQ(std::memcmp(sa.ranges.data(), sb.ranges.data(), bytes), 0);  // NaN-safe compare
  EXPECT_NE(std::memcmp(sa.ranges.data(), sc.ranges.data(), bytes), 0);
  a.reseed(42);
  const LaserScan again = a.scan(w, WorldPose::Zero(), kNoLegs, 0.0);
  EXPECT_EQ(std::memcmp(sa.ranges.data(), again.ranges.data(), bytes), 0);
  EXPECT_NE(std::memcmp(sa.ranges.data(), a.scan(w, WorldPose::Zero(), kNoLegs, 0.0).ranges.data(),
                        bytes), 0);  // the stream moves on
}

TEST(LidarSim, LegsAreSeenOnlyWherePastTheOutline) {
  // Default legs stand inside the frame (x = -0.33, 6 cm in from the rear edge at their back):
  // both LiDARs' blind sectors are the frame's inside, so no beam reaches them, and no beam
  // hits the walker's own body (an empty world reads +Inf everywhere).
  const LegModel legs;
  LidarSim rear(exact(iwander_cbmpc::sim::rearLeftLidar()), 1);
  LidarSim front(exact(iwander_cbmpc::sim::frontRightLidar()), 1);
  for (float r : rear.scan(World(), WorldPose(3.0, -1.0, 0.7), legs, 0.0).ranges) {
    EXPECT_EQ(r, std::numeric_limits<float>::infinity());
  }
  for (float r : front.scan(World(), WorldPose::Zero(), legs, 0.0).ranges) {
    EXPECT_EQ(r, std::numeric_limits<float>::infinity());
  }
  // Legs centred on the rear edge x = -0.45 at y = +-0.15 reach past it: the rear-left LiDAR
  // at (-0.45, 0.40) sees them; its last beam (sensor angle pi, base angle -pi/2) runs down
  // x = -0.45 and meets the left leg 0.25 - 0.06 = 0.19 m away.
  LegModel at_edge = legs;
  at_edge.left.x() = -0.45;
  at_edge.right.x() = -0.45;
  const LaserScan seen = rear.scan(World(), WorldPose(3.0, -1.0, 0.7), at_edge, 0.0);
  EXPECT_NEAR(seen.ranges.back(), 0.19, 1e-6);
  int hits = 0;
  for (float r : seen.ranges) hits += std::isfinite(r) ? 1 : 0;
  EXPECT_GT(hits, 5);
  // A leg moved out beside the right face is seen by the front-right LiDAR straight back
  // along y = -0.40 (beam 0): leg centre (-0.2, -0.40), 0.65 - 0.06 m away.
  LegModel stepped = legs;
  stepped.right = Point2(-0.2, -0.40);
  EXPECT_NEAR(front.scan(World(), WorldPose::Zero(), stepped, 0.0).ranges[0], 0.59, 1e-6);
}

TEST(LidarSim, UnusableSettingsAreRejected) {
  LidarSimSettings s;
  s.angle_increment = 0.0;
  EXPECT_THROW(LidarSim(s, 1), std::invalid_argument);
  s = LidarSimSettings{};
  s.range_min = 6.0;
  EXPECT_THROW(LidarSim(s, 1), std::invalid_argument);
  s = LidarSimSettings{};
  s.dropout_probability = 1.5;
  EXPECT_THROW(LidarSim(s, 1), std::invalid_argument);
  s = LidarSimSettings{};
  s.range_noise_sigma = std::nan("");
  EXPECT_THROW(LidarSim(s, 1), std::invalid_argument);
}

// robot.launch publishes the walker's mounts as literal static transforms (a launch file cannot
// compute them); they must be where the simulated LiDARs are, on the default footprint's
// corners, or a simulated run and the robot would see different walkers.
TEST(LidarSim, RobotLaunchMountsAreTheFootprintCorners) {
  const std::string launch = std::string(IWANDER_WORLDS_DIR) + "/../../launch/robot.launch";
  std::ifstream in(launch);
  ASSERT_TRUE(in.good()) << launch;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& [frame, settings] :
       {std::pair<std::string, LidarSimSettings>{"lidar_front_right_frame",
                                                 iwander_cbmpc::sim::frontRightLidar()},
        {"lidar_rear_left_frame", iwander_cbmpc::sim::rearLeftLidar()}}) {
    // args="x y z yaw pitch roll $(arg base_frame) $(arg <frame>)"
    const std::regex mount("args=\"([-0-9.]+) ([-0-9.]+) ([-0-9.]+) ([-0-9.]+) 0 0 "
                           "\\$\\(arg base_frame\\) \\$\\(arg " + frame + "\\)\"");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, mount)) << frame << " mount not found in " << launch;
    EXPECT_NEAR(std::stod(m[1]), settings.mount.x, 1e-9) << frame;
    EXPECT_NEAR(std::stod(m[2]), settings.mount.y, 1e-9) << frame;
    EXPECT_NEAR(std::stod(m[3]), settings.mount.z, 1e-9) << frame;
    EXPECT_NEAR(std::stod(m[4]), settings.mount.yaw, 1e-7) << frame;  // 8 digits in the file
  }
}

TEST(LidarSim, MountsFollowTheFootprint) {
  iwander_cbmpc::FootprintSettings footprint;
  footprint.half_length = 0.6;
  footprint.half_width = 0.35;
  const auto front = iwander_cbmpc::sim::frontRightLidar(footprint).mount;
  const auto rear = iwander_cbmpc::sim::rearLeftLidar(footprint).mount;
  EXPECT_DOUBLE_EQ(front.x, 0.6);
  EXPECT_DOUBLE_EQ(front.y, -0.35);
  EXPECT_DOUBLE_EQ(rear.x, -0.6);
  EXPECT_DOUBLE_EQ(rear.y, 0.35);
  EXPECT_DOUBLE_EQ(front.z, iwander_cbmpc::sim::kLidarMountHeight);
}
