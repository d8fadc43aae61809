#include "iwander_cbmpc/sim/lidar_sim.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kPi = 3.141592653589793;

// The ray o + t d (d unit) against a circle: smallest t >= 0 or +inf (0 from inside).
double rayCircle(const Point2& o, const Eigen::Vector2d& d, const Point2& center, double r) {
  const Eigen::Vector2d m = o - center;
  const double c = m.squaredNorm() - r * r;
  if (c <= 0.0) return 0.0;
  const double b = m.dot(d);
  const double disc = b * b - c;
  if (b >= 0.0 || disc < 0.0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(disc);
}

Point2 toWorld(const WorldPose& pose, const Point2& base) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  return Point2(pose.x() + c * base.x() - s * base.y(), pose.y() + s * base.x() + c * base.y());
}

}  // namespace

LidarSimSettings frontRightLidar(const FootprintSettings& footprint) {
  LidarSimSettings s;
  s.mount = perception::MountPose{footprint.half_length, -footprint.half_width, kLidarMountHeight,
                                  -kPi / 2.0};
  return s;
}

LidarSimSettings rearLeftLidar(const FootprintSettings& footprint) {
  LidarSimSettings s;
  s.mount = perception::MountPose{-footprint.half_length, footprint.half_width, kLidarMountHeight,
                                  kPi / 2.0};
  return s;
}

LidarSim::LidarSim(const LidarSimSettings& settings, std::uint32_t seed)
    : settings_(settings), beams_(0), rng_(seed) {
  const LidarSimSettings& s = settings_;
  const bool finite = std::isfinite(s.angle_min) && std::isfinite(s.angle_max) &&
                      std::isfinite(s.angle_increment) && std::isfinite(s.range_min) &&
                      std::isfinite(s.range_max) && std::isfinite(s.range_noise_sigma) &&
                      std::isfinite(s.dropout_probability) && std::isfinite(s.scan_period_s) &&
                      std::isfinite(s.mount.x) && std::isfinite(s.mount.y) &&
                      std::isfinite(s.mount.yaw);
  if (!finite || !(s.angle_increment > 0.0) || s.angle_max < s.angle_min ||
      s.range_min < 0.0 || !(s.range_min < s.range_max) || s.range_noise_sigma < 0.0 ||
      s.dropout_probability < 0.0 || s.dropout_probability > 1.0 || !(s.scan_period_s > 0.0)) {
    throw std::invalid_argument("LidarSim: unusable settings");
  }
  // Rounding, not truncation: 3 pi / 2 / (pi / 720) is 1080 only up to rounding.
  beams_ = static_cast<int>(std::lround((s.angle_max - s.angle_min) / s.angle_increment)) + 1;
}

double LidarSim::trueRange(const World& world, const WorldPose& pose, const LegModel& legs,
                           int beam) const {
  const LidarSimSettings& s = settings_;
  const Point2 origin = toWorld(pose, Point2(s.mount.x, s.mount.y));
  const double angle = pose.z() + s.mount.yaw + s.angle_min + beam * s.angle_increment;
  const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
  double r = world.rayCast(origin, d, s.range_max);
  if (legs.enabled) {
    r = std::min(r, rayCircle(origin, d, toWorld(pose, legs.left), legs.radius));
    r = std::min(r, rayCircle(origin, d, toWorld(pose, legs.right), legs.radius));
  }
  return r <= s.range_max ? r : std::numeric_limits<double>::infinity();
}

perception::LaserScan LidarSim::scan(const World& world, const WorldPose& pose,
                                     const LegModel& legs, double stamp_s) {
  const LidarSimSettings& s = settings_;
  perception::LaserScan out;
  out.angle_min = s.angle_min;
  out.angle_increment = s.angle_increment;
  out.angle_max = s.angle_min + (beams_ - 1) * s.angle_increment;
  out.scan_time = s.scan_period_s;
  // A spinning scanner covers a full turn per period; the beams are spread over it.
  out.time_increment = s.scan_period_s * s.angle_increment / (2.0 * kPi);
  out.range_min = s.range_min;
  out.range_max = s.range_max;
  out.stamp_s = stamp_s;
  out.ranges.resize(static_cast<std::size_t>(beams_));
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < beams_; ++i) {
    // Both draws are taken for every beam, so one beam's outcome never shifts the stream of
    // the next: a changed obstacle changes only the beams that see it.
    const double u = uniform(rng_);
    const double n = noise(rng_);
    const double r = trueRange(world, pose, legs, i);
    float value = 0.0f;
    if (u < s.dropout_probability) {
      value = std::numeric_limits<float>::quiet_NaN();
    } else if (r < s.range_min) {
      value = -std::numeric_limits<float>::infinity();
    } else if (!std::isfinite(r)) {
      value = std::numeric_limits<float>::infinity();
    } else {
      value = static_cast<float>(
          std::clamp(r + s.range_noise_sigma * n, s.range_min, s.range_max));
    }
    out.ranges[static_cast<std::size_t>(i)] = value;
  }
  return out;
}

}  // namespace sim
}  // namespace iwander_cbmpc
