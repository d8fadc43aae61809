// A simulated 2D LiDAR: ray casts in the World from a sensor mounted on the walker,
// with the paper's field, resolution and rate, and the faults a real Hokuyo shows.
//
// Beam i points at angle_min + i * angle_increment in the sensor frame; the sensor sits at
// MountPose (x, y, yaw) in the base frame, the base at the walker pose in the world. Ranges
// follow REP 117: a surface closer than range_min is -Inf (too close to measure), no surface
// within range_max is +Inf, a dropout is NaN. Valid ranges get Gaussian noise and are clamped
// to [range_min, range_max] so that they stay valid readings.
//
// The walker's own frame is not modelled (its struts are filtered by the fusion's self-hit
// boxes on the robot; here they simply are not there), but the user's legs are: two circles at
// base-frame positions, which move with the walker and are seen by both LiDARs.
#pragma once

#include <cstdint>
#include <random>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {

struct LidarSimSettings {
  /// Sensor frame in the base frame [m, m, m, rad]; frontRightLidar() and rearLeftLidar() put
  /// it on a corner of the footprint.
  perception::MountPose mount;
  double angle_min = -1.5707963267948966;  ///< first beam [rad], sensor frame (-90 deg)
  double angle_max = 3.141592653589793;    ///< last beam [rad] (+180 deg): 270 deg field
  double angle_increment = 0.004363323129985824;  ///< 0.25 deg [rad]: 1081 beams
  double range_min = 0.06;  ///< [m]; not in the paper: a Hokuyo UST-class minimum
  double range_max = 5.0;   ///< [m] (the paper's 5 m)
  double scan_period_s = 0.025;  ///< 40 Hz [s]
  /// Standard deviation of the range noise [m]. Not in the paper: 0.01 m is a Hokuyo-class
  /// repeatability; 0 gives exact ranges.
  double range_noise_sigma = 0.01;
  /// Probability that a beam reads NaN, independently per beam [-]. Not in the paper.
  double dropout_probability = 0.0;
};

/// The user's legs: two circles in the base frame [m]. Not in the paper. With both LiDARs at
/// footprint corners and their 270 deg fields facing out, no beam enters the footprint: a leg is
/// seen only where it reaches past the footprint's outline. The default stands the user inside
/// the frame near its open rear, feet 0.30 m apart, 6 cm in from the rear edge (x = -a), so with
/// the paper's mounts the legs are not seen; a leg placed past the outline is. A leg outside
/// the footprint would be an obstacle the walker carries along, and hiding it with a self-hit
/// box would hide the world there too (perception::FusionSettings keeps boxes inside).
struct LegModel {
  bool enabled = true;
  Point2 left{-0.33, 0.15};    ///< [m], base frame
  Point2 right{-0.33, -0.15};  ///< [m], base frame
  double radius = 0.06;        ///< [m]
};

/// The paper's two mounts (front-right, rear-left), with the default scan parameters.
/// Height of the paper's LiDARs' scan plane above the floor [m].
constexpr double kLidarMountHeight = 0.30;
/// The paper's mounts: on the front-right corner (a, -b) yawed -90 deg and on the rear-left
/// corner (-a, b) yawed +90 deg, so that each 270 deg field looks away from the frame.
LidarSimSettings frontRightLidar(const FootprintSettings& footprint = FootprintSettings());
LidarSimSettings rearLeftLidar(const FootprintSettings& footprint = FootprintSettings());

class LidarSim {
 public:
  /// Throws std::invalid_argument on unusable settings (increment <= 0, max < min, range_min
  /// outside [0, range_max), sigma < 0, probability outside [0, 1], non-finite values).
  LidarSim(const LidarSimSettings& settings, std::uint32_t seed);

  const LidarSimSettings& settings() const { return settings_; }
  /// Number of beams: round((angle_max - angle_min) / angle_increment) + 1.
  int beamCount() const { return beams_; }

  /// Restarts the random stream: the same seed gives the same scans again.
  void reseed(std::uint32_t seed) { rng_.seed(seed); }

  /// The scan of `world` (plus `legs`) from the walker at `pose` [m, m, rad], stamped stamp_s.
  perception::LaserScan scan(const World& world, const WorldPose& pose, const LegModel& legs,
                             double stamp_s);

  /// The exact (noise- and dropout-free) distance beam i would measure, before the REP 117
  /// mapping: +inf when nothing is hit within range_max [m].
  double trueRange(const World& world, const WorldPose& pose, const LegModel& legs,
                   int beam) const;

 private:
  LidarSimSettings settings_;
  int beams_;
  std::mt19937 rng_;
};

}  // namespace sim
}  // namespace iwander_cbmpc
