#include "iwander_cbmpc/perception/scan_fusion.h"

#include "iwander_cbmpc/core/footprint_cbf.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace iwander_cbmpc {
namespace perception {
namespace {

// Two 2048-beam scans: the largest LiDARs a walker carries (the paper's give 1081 beams).
constexpr std::size_t kInitialPointCapacity = 2 * 2048;
// PCL's leaf layout holds one int per voxel of the cloud's bounding box; 4 Mi voxels (16 MiB)
// bounds it for the worst cloud the validated settings allow.
constexpr double kMaxVoxelCount = 4194304.0;
constexpr int kMaxPointsLimit = 10000;
constexpr int kMaxBeamsLimit = 65536;

void addViolation(std::vector<SettingsViolation>& out, const std::string& key, double value,
                  const std::string& why) {
  std::ostringstream os;
  os << "is " << value << ", " << why;
  out.push_back({key, os.str()});
}

// NaN fails every comparison, so each check is written as "holds", not "fails".
void checkPositive(std::vector<SettingsViolation>& out, const std::string& key, double v) {
  if (!(std::isfinite(v) && v > 0.0)) addViolation(out, key, v, "must be finite and > 0 [m]");
}

}  // namespace

const char* toString(ScanError error) {
  switch (error) {
    case ScanError::kOk: return "ok";
    case ScanError::kNonFiniteField: return "non-finite angle, range limit or stamp";
    case ScanError::kBadAngleIncrement: return "angle_increment not finite and > 0";
    case ScanError::kBadRangeLimits: return "range_min < 0 or range_min > range_max";
    case ScanError::kEmptyRanges: return "no ranges";
    case ScanError::kTooManyBeams: return "more beams than max_beams";
    case ScanError::kRangeCountMismatch: return "ranges count does not match the angles";
    case ScanError::kIntensityCountMismatch: return "intensities count differs from ranges";
    case ScanError::kInvalidMount: return "mount pose not finite or too far from the base";
  }
  return "unknown scan error";
}

double expectedBeamCount(const LaserScan& scan) {
  return std::floor((scan.angle_max - scan.angle_min) / scan.angle_increment + 0.5) + 1.0;
}

std::uint64_t FusionCounters::scansRejected() const {
  std::uint64_t total = 0;
  for (const auto n : scans_rejected) total += n;
  return total;
}

std::vector<SettingsViolation> FusionSettings::checkSafeEnvelope(double safety_margin) const {
  std::vector<SettingsViolation> v;
  if (!(side_surface_tolerance < safety_margin)) {
    std::ostringstream os;
    os << "is " << side_surface_tolerance << ", outside the safe envelope [0, ocp.safety_margin = "
       << safety_margin << ") m: a side-surface sample held at its floor could leave a "
       << "neighbour inside the footprint";
    v.push_back({"side_surface_tolerance", os.str()});
  }
  return v;
}

const std::vector<SettingsField<FusionSettings>>& fusionSettingsFields() {
  using S = FusionSettings;
  static const std::vector<SettingsField<S>> table = {
      {positiveField("voxel_size", 1, "m", "-", "Sec. II-A",
                     "kept points at least this far apart (the paper's 0.10 m)"),
       IWANDER_FIELD_SCALAR(S, voxel_size)},
      {positiveField("max_range", 1, "m", "-", "not in paper",
                     "returns beyond this are dropped whatever range_max says"),
       IWANDER_FIELD_SCALAR(S, max_range)},
      {nonNegativeField("max_mount_offset", 1, "m", "-", "not in paper",
                        "a mount farther from the base origin is a tf error"),
       IWANDER_FIELD_SCALAR(S, max_mount_offset)},
      {nonNegativeField("too_close_range", 1, "m", "-", "not in paper",
                        "a -Inf beam's obstacle at min(this, range_min) along the beam"),
       IWANDER_FIELD_SCALAR(S, too_close_range)},
      {nonNegativeField("near_distance", 1, "m", "-", "not in paper",
                        "points nearer the footprint are thinned to near_spacing"),
       IWANDER_FIELD_SCALAR(S, near_distance)},
      {positiveField("near_spacing", 1, "m", "-", "not in paper",
                     "spacing of the points within near_distance"),
       IWANDER_FIELD_SCALAR(S, near_spacing)},
      {integerField("points_per_side", 0, kMaxPointsLimit, "points", "-", "not in paper",
                    "of the controller's points, this many go first to each side's nearest"),
       IWANDER_FIELD_SCALAR(S, points_per_side)},
      {realField("too_close_angular_spacing", 1, "rad", 0.0, true, 3.14159265358979323846, false,
                 "-", "not in paper", "too-close near ends of one sensor kept one per this angle"),
       IWANDER_FIELD_SCALAR(S, too_close_angular_spacing)},
      {nonNegativeField("side_surface_tolerance", 1, "m", "-", "not in paper",
                        "beyond a corner: surface within voxel_size this much nearer to the "
                        "side face"),
       IWANDER_FIELD_SCALAR(S, side_surface_tolerance)},
      {integerField("max_beams", 1, kMaxBeamsLimit, "beams", "-", "not in paper",
                    "a scan with more beams is rejected whole"),
       IWANDER_FIELD_SCALAR(S, max_beams)},
  };
  return table;
}

std::vector<SettingsViolation> FusionSettings::validate() const {
  std::vector<SettingsViolation> out;
  checkFields(fusionSettingsFields(), *this, out);
  if (max_points < 1 || max_points > kMaxPointsLimit) {
    addViolation(out, "max_points", max_points,
                 "must be in [1, " + std::to_string(kMaxPointsLimit) + "]");
  }
  checkPositive(out, "footprint.half_length", footprint.half_length);
  checkPositive(out, "footprint.half_width", footprint.half_width);
  for (std::size_t b = 0; b < self_hit_boxes.size(); ++b) {
    const SelfHitBox& box = self_hit_boxes[b];
    const std::string prefix = "self_hit_boxes[" + std::to_string(b) + "].";
    for (int d = 0; d < 3; ++d) {
      const std::string axis = "[" + std::to_string(d) + "]";
      if (std::isnan(box.min[d])) addViolation(out, prefix + "min" + axis, box.min[d], "is NaN");
      if (std::isnan(box.max[d])) addViolation(out, prefix + "max" + axis, box.max[d], "is NaN");
      if (box.min[d] > box.max[d]) {
        addViolation(out, prefix + "max" + axis, box.max[d], "must be >= min" + axis + " [m]");
      }
    }
    // A box reaching outside the footprint would hide real obstacles next to the walker, a
    // blind zone the CBF cannot guard: self hits are only ever inside the frame.
    const double half[2] = {footprint.half_length, footprint.half_width};
    for (int d = 0; d < 2; ++d) {
      const std::string axis = "[" + std::to_string(d) + "]";
      if (box.min[d] < -half[d]) {
        addViolation(out, prefix + "min" + axis, box.min[d],
                     "must be >= " + std::to_string(-half[d]) + ": inside the footprint [m]");
      }
      if (box.max[d] > half[d]) {
        addViolation(out, prefix + "max" + axis, box.max[d],
                     "must be <= " + std::to_string(half[d]) + ": inside the footprint [m]");
      }
    }
  }
  if (out.empty()) {
    // Every fused point lies within max_range + max_mount_offset of the base origin.
    const double side = std::ceil(2.0 * (max_range + max_mount_offset) / voxel_size) + 1.0;
    if (side * side > kMaxVoxelCount) {
      std::ostringstream why;
      why << "too small for max_range + max_mount_offset: up to " << side * side
          << " voxels, more than " << kMaxVoxelCount;
      addViolation(out, "voxel_size", voxel_size, why.str());
    }
  }
  return out;
}

// Bins points with pcl::VoxelGrid and reports, per point, the index of its voxel. The
// centroids PCL computes on the way are discarded (see the header: they hide proximity).
class ScanFusion::VoxelBinner {
 public:
  VoxelBinner(double voxel_size, std::size_t capacity)
      : cloud_(new pcl::PointCloud<pcl::PointXYZ>), centroids_(new pcl::PointCloud<pcl::PointXYZ>) {
    const auto leaf = static_cast<float>(voxel_size);
    grid_.setLeafSize(leaf, leaf, leaf);
    grid_.setSaveLeafLayout(true);  // needed for getCentroidIndex()
    grid_.setDownsampleAllData(false);
    cloud_->reserve(capacity);
    centroids_->reserve(capacity);
  }

  // Fills voxel_of[i] in [0, voxel count) for points[i]; returns the voxel count.
  int bin(const PointList& points, std::vector<int>& voxel_of) {
    cloud_->resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      // z = 0 for every point: the scans are planar and both LiDARs' points share one map, so
      // the bins must be 2D even when the mounts differ in height.
      (*cloud_)[i] = pcl::PointXYZ(static_cast<float>(points[i].x()),
                                   static_cast<float>(points[i].y()), 0.0f);
    }
    cloud_->is_dense = true;  // only finite points are ever added: PCL may skip its own check
    grid_.setInputCloud(cloud_);
    grid_.filter(*centroids_);
    voxel_of.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      voxel_of[i] = grid_.getCentroidIndex((*cloud_)[i]);
    }
    return static_cast<int>(centroids_->size());
  }

 private:
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids_;
  pcl::VoxelGrid<pcl::PointXYZ> grid_;
};

ScanFusion::ScanFusion(const FusionSettings& settings)
    : settings_(settings),
      oldest_stamp_s_(std::numeric_limits<double>::quiet_NaN()) {
  const auto violations = settings.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid fusion settings: " + describe(violations));
  }
  binner_ = std::make_unique<VoxelBinner>(settings.voxel_size, kInitialPointCapacity);
  fused_.reserve(kInitialPointCapacity);
  rank_.reserve(kInitialPointCapacity);
  too_close_dir_.reserve(kInitialPointCapacity);
  far_ends_.reserve(kInitialPointCapacity);
  for (auto& directions : beam_directions_) directions.cos_sin.reserve(kInitialPointCapacity / 2);
  voxel_of_point_.reserve(kInitialPointCapacity);
  nearest_in_voxel_.reserve(kInitialPointCapacity);
  candidates_.reserve(kInitialPointCapacity);
  obstacles_.reserve(static_cast<std::size_t>(settings.max_points));
  obstacle_kinds_.reserve(static_cast<std::size_t>(settings.max_points));
  near_kept_.reserve(kInitialPointCapacity);
  kept_too_close_dir_.reserve(kInitialPointCapacity);
  spaced_.reserve(kInitialPointCapacity);
  spaced_rank_.reserve(kInitialPointCapacity);
  spaced_side_.reserve(kInitialPointCapacity);
  selected_.reserve(kInitialPointCapacity);
}

BeamReading classifyBeam(float range, double range_min, double range_max) {
  if (std::isnan(range)) return BeamReading::kInvalid;
  if (std::isinf(range)) return range > 0.0f ? BeamReading::kNoReturn : BeamReading::kTooClose;
  return range >= range_min && range <= range_max ? BeamReading::kReturn
                                                  : BeamReading::kOutOfLimits;
}

double validBeamFraction(const std::vector<float>& ranges, double range_min, double range_max) {
  if (ranges.empty() || !std::isfinite(range_min) || !std::isfinite(range_max)) return 0.0;
  std::size_t valid = 0;
  for (const float r : ranges) {
    const BeamReading reading = classifyBeam(r, range_min, range_max);
    valid += reading == BeamReading::kInvalid || reading == BeamReading::kOutOfLimits ? 0 : 1;
  }
  return static_cast<double>(valid) / static_cast<double>(ranges.size());
}

ScanFusion::~ScanFusion() = default;
ScanFusion::ScanFusion(ScanFusion&&) noexcept = default;
ScanFusion& ScanFusion::operator=(ScanFusion&&) noexcept = default;

ScanError ScanFusion::check(const LaserScan& scan, const MountPose& mount) const {
  if (!(std::isfinite(scan.angle_min) && std::isfinite(scan.angle_max) &&
        std::isfinite(scan.range_min) && std::isfinite(scan.range_max) &&
        std::isfinite(scan.stamp_s))) {
    return ScanError::kNonFiniteField;
  }
  if (!(std::isfinite(scan.angle_increment) && scan.angle_increment > 0.0)) {
    return ScanError::kBadAngleIncrement;
  }
  if (!(scan.range_min >= 0.0 && scan.range_min <= scan.range_max)) {
    return ScanError::kBadRangeLimits;
  }
  if (scan.ranges.empty()) return ScanError::kEmptyRanges;
  if (scan.ranges.size() > static_cast<std::size_t>(settings_.max_beams)) {
    return ScanError::kTooManyBeams;
  }
  // +-1 beam: drivers differ on whether angle_max is the last beam or one past it.
  if (!(std::abs(static_cast<double>(scan.ranges.size()) - expectedBeamCount(scan)) <= 1.0)) {
    return ScanError::kRangeCountMismatch;
  }
  if (!scan.intensities.empty() && scan.intensities.size() != scan.ranges.size()) {
    return ScanError::kIntensityCountMismatch;
  }
  if (!(std::isfinite(mount.x) && std::isfinite(mount.y) && std::isfinite(mount.z) &&
        std::isfinite(mount.yaw) &&
        std::hypot(mount.x, mount.y) <= settings_.max_mount_offset)) {
    return ScanError::kInvalidMount;
  }
  return ScanError::kOk;
}

const std::vector<Eigen::Vector2d>& ScanFusion::beamDirections(const LaserScan& scan) {
  for (const auto& directions : beam_directions_) {
    if (directions.angle_min == scan.angle_min &&
        directions.angle_increment == scan.angle_increment &&
        directions.cos_sin.size() == scan.ranges.size()) {
      return directions.cos_sin;
    }
  }
  BeamDirections& directions = beam_directions_[next_beam_directions_];
  next_beam_directions_ = (next_beam_directions_ + 1) % beam_directions_.size();
  directions.angle_min = scan.angle_min;
  directions.angle_increment = scan.angle_increment;
  directions.cos_sin.resize(scan.ranges.size());
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double angle = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    directions.cos_sin[i] = Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return directions.cos_sin;
}

double ScanFusion::clearanceRank(const Point2& p) const {
  const double ex = std::abs(p.x()) - settings_.footprint.half_length;
  const double ey = std::abs(p.y()) - settings_.footprint.half_width;
  if (ex <= 0.0 && ey <= 0.0) {
    const double depth = std::max(ex, ey);
    return -depth * depth;
  }
  const double dx = std::max(ex, 0.0);
  const double dy = std::max(ey, 0.0);
  return dx * dx + dy * dy;
}

bool ScanFusion::isSelfHit(const Eigen::Vector3d& p) const {
  for (const SelfHitBox& box : settings_.self_hit_boxes) {
    if ((p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all()) return true;
  }
  return false;
}

ScanError ScanFusion::addScan(const LaserScan& scan, const MountPose& mount) {
  const ScanError error = check(scan, mount);
  if (error != ScanError::kOk) {
    ++counters_.scans_rejected[static_cast<int>(error)];
    return error;
  }
  ++counters_.scans_accepted;
  counters_.beams += scan.ranges.size();
  ++scans_since_clear_;
  // Written so that the NaN of "no scan yet" also takes the stamp.
  if (!(oldest_stamp_s_ <= scan.stamp_s)) oldest_stamp_s_ = scan.stamp_s;

  const double cos_yaw = std::cos(mount.yaw);
  const double sin_yaw = std::sin(mount.yaw);
  const double range_limit = std::min(scan.range_max, settings_.max_range);
  const std::vector<Eigen::Vector2d>& directions = beamDirections(scan);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const float raw = scan.ranges[i];
    double r;
    if (std::isnan(raw)) {
      ++counters_.invalid;
      continue;
    } else if (std::isinf(raw)) {
      if (raw > 0.0f) {
        ++counters_.no_return;
        continue;
      }
      // Something is nearer than the sensor can measure; range_min is the farthest it can be.
      // Beyond max_range it is out of interest like any other far return.
      if (scan.range_min > settings_.max_range) {
        ++counters_.out_of_range;
        continue;
      }
      ++counters_.too_close;
      // The obstacle is somewhere in [0, range_min]; the walker's LiDARs sit on the footprint's
      // corners, so placing it at range_min would hide up to range_min of proximity right where
      // the footprint is. too_close_range puts it near the sensor instead (conservative).
      r = std::min(settings_.too_close_range, scan.range_min);
    } else {
      r = raw;
      if (!(r >= scan.range_min && r <= range_limit)) {
        ++counters_.out_of_range;
        continue;
      }
    }
    const Eigen::Vector2d beam(cos_yaw * directions[i].x() - sin_yaw * directions[i].y(),
                               sin_yaw * directions[i].x() + cos_yaw * directions[i].y());
    const Eigen::Vector3d p(mount.x + r * beam.x(), mount.y + r * beam.y(), mount.z);
    if (isSelfHit(p)) {
      ++counters_.self_hits;
      continue;
    }
    fused_.emplace_back(p.x(), p.y());
    rank_.push_back(clearanceRank(fused_.back()));
    too_close_dir_.push_back(std::isinf(raw) ? beam : Eigen::Vector2d::Zero());
    ++counters_.points_in;
    thinned_ = false;
    if (std::isinf(raw)) {
      // The far end of where the obstacle can be, for the stopping guard: the near end says
      // which way the corner must not move, the far end how far ahead a surface may stand.
      const Eigen::Vector3d far(mount.x + scan.range_min * beam.x(),
                                mount.y + scan.range_min * beam.y(), mount.z);
      if (!isSelfHit(far)) far_ends_.emplace_back(far.x(), far.y());
    }
  }
  return ScanError::kOk;
}

void ScanFusion::surfacePoints(PointList& out) const {
  out.assign(far_ends_.begin(), far_ends_.end());
  for (std::size_t i = 0; i < fused_.size(); ++i) {
    if (too_close_dir_[i].isZero(0.0)) out.push_back(fused_[i]);
  }
}

void ScanFusion::clear() {
  fused_.clear();
  rank_.clear();
  too_close_dir_.clear();
  far_ends_.clear();
  obstacles_.clear();
  obstacle_kinds_.clear();
  thinned_ = true;
  oldest_stamp_s_ = std::numeric_limits<double>::quiet_NaN();
  scans_since_clear_ = 0;
}

const PointList& ScanFusion::obstacles() {
  if (!thinned_) thin();
  return obstacles_;
}

bool ScanFusion::isSideSurfaceSample(const Point2& p, const FootprintCbf& cbf) const {
  // ex, ey: the point's values on the two faces of the corner it lies beyond (front or back,
  // left or right). Only a side face (left, right) as the smaller one: the header says why.
  const double ex = std::abs(p.x()) - cbf.halfLength();
  const double ey = std::abs(p.y()) - cbf.halfWidth();
  if (!(ex > 0.0 && ey > 0.0 && ey <= ex)) return false;
  const Eigen::Vector2d normal(0.0, p.y() > 0.0 ? 1.0 : -1.0);
  const double offset = cbf.halfWidth();
  const double lowest = ey - settings_.side_surface_tolerance;
  const double radius_sq = settings_.voxel_size * settings_.voxel_size;
  // Every place a surface is or may be (surfacePoints()): the far ends of too-close beams and
  // the measured returns; near ends bound a beam's direction only and have their own rows.
  const auto nearer = [&](const Point2& q) {
    return (q - p).squaredNorm() <= radius_sq && normal.dot(q) - offset < lowest;
  };
  for (const Point2& q : far_ends_) {
    if (nearer(q)) return false;
  }
  for (std::size_t i = 0; i < fused_.size(); ++i) {
    if (too_close_dir_[i].isZero(0.0) && nearer(fused_[i])) return false;
  }
  return true;
}

void ScanFusion::thin() {
  thinned_ = true;
  obstacles_.clear();
  obstacle_kinds_.clear();
  if (fused_.empty()) return;

  // Per voxel, the point nearest to the footprint (ties: the earlier point).
  const int voxels = binner_->bin(fused_, voxel_of_point_);
  // Per voxel and kind (measured, too-close near end): a near end stands for a beam's
  // direction, not a surface, and must not take a measured surface's place.
  nearest_in_voxel_.assign(2 * static_cast<std::size_t>(voxels), -1);
  const auto slot = [this](std::size_t i) {
    return 2 * static_cast<std::size_t>(voxel_of_point_[i]) + (too_close_dir_[i].isZero(0.0) ? 0 : 1);
  };
  for (std::size_t i = 0; i < fused_.size(); ++i) {
    int& nearest = nearest_in_voxel_[slot(i)];
    if (nearest < 0 || rank_[i] < rank_[static_cast<std::size_t>(nearest)]) {
      nearest = static_cast<int>(i);
    }
  }
  candidates_.clear();
  for (const int i : nearest_in_voxel_) {
    if (i >= 0) candidates_.emplace_back(rank_[static_cast<std::size_t>(i)], i);
  }
  // Points within near_distance of the footprint all compete, not only one per voxel: there a
  // footprint corner can reach between two points a voxel apart, so they are thinned finer.
  // (Ranks are signed squared clearances: points inside the footprint are near too.)
  const bool fine = settings_.near_distance > 0.0;
  const double near_sq = settings_.near_distance * settings_.near_distance;
  for (std::size_t i = 0; fine && i < fused_.size(); ++i) {
    if (rank_[i] < near_sq && nearest_in_voxel_[slot(i)] != static_cast<int>(i)) {
      candidates_.emplace_back(rank_[i], static_cast<int>(i));
    }
  }
  std::sort(candidates_.begin(), candidates_.end());

  // Greedy spacing, nearest first. Points of neighbouring voxels can be closer than a voxel;
  // the nearer one wins. A point's fate depends only on the points before it, so the spaced
  // list is a prefix-stable, nearest-first thinning.
  const double min_distance_sq = settings_.voxel_size * settings_.voxel_size;
  const double near_spacing_sq = settings_.near_spacing * settings_.near_spacing;
  const auto max_points = static_cast<std::size_t>(settings_.max_points);
  const auto per_side =
      static_cast<std::size_t>(std::min(settings_.points_per_side, settings_.max_points / 4));
  // Two too-close points are spaced when their beams differ by the angular spacing (they are
  // all within too_close_range of a sensor, so distance says nothing about them).
  const double too_close_cos = std::cos(settings_.too_close_angular_spacing);
  const FootprintCbf cbf(settings_.footprint);
  near_kept_.clear();
  kept_too_close_dir_.clear();
  spaced_.clear();
  spaced_rank_.clear();
  spaced_side_.clear();
  std::array<std::size_t, kFaceCount> side_count{};
  std::size_t sides_short = per_side > 0 ? kFaceCount : 0;  // sides below their reserve
  for (const auto& candidate : candidates_) {
    // Once max_points are spaced, go on only while a side still lacks its reserved points.
    if (spaced_.size() >= max_points && sides_short == 0) break;
    const auto index = static_cast<std::size_t>(candidate.second);
    const Point2& p = fused_[index];
    const Eigen::Vector2d& dir = too_close_dir_[index];
    const bool too_close = dir.x() != 0.0 || dir.y() != 0.0;
    const bool near = fine && candidate.first < near_sq;
    const int side = cbf.activeFace(p);
    if (spaced_.size() >= max_points && side_count[static_cast<std::size_t>(side)] >= per_side) {
      continue;  // only a short side can still gain a point
    }
    bool spaced = true;
    for (std::size_t j = 0; spaced && j < spaced_.size(); ++j) {
      const Eigen::Vector2d& kept_dir = kept_too_close_dir_[j];
      if (too_close && (kept_dir.x() != 0.0 || kept_dir.y() != 0.0)) {
        spaced = dir.dot(kept_dir) <= too_close_cos ||
                 (p - spaced_[j]).squaredNorm() >= near_spacing_sq;
        continue;
      }
      if (too_close != (kept_dir.x() != 0.0 || kept_dir.y() != 0.0)) continue;  // other kind
      const double limit = near && near_kept_[j] ? near_spacing_sq : min_distance_sq;
      spaced = (p - spaced_[j]).squaredNorm() >= limit;
    }
    if (spaced) {
      spaced_.push_back(p);
      spaced_rank_.push_back(candidate.first);
      spaced_side_.push_back(side);
      near_kept_.push_back(near);
      kept_too_close_dir_.push_back(dir);
      if (per_side > 0 && ++side_count[static_cast<std::size_t>(side)] == per_side) --sides_short;
    }
  }
  // The reserve of each side, then the nearest of the rest; handed over nearest first.
  selected_.assign(spaced_.size(), 0);
  std::size_t chosen = 0;
  std::array<std::size_t, kFaceCount> taken{};
  for (std::size_t i = 0; i < spaced_.size() && chosen < max_points; ++i) {
    std::size_t& n = taken[static_cast<std::size_t>(spaced_side_[i])];
    if (n < per_side) {
      ++n;
      selected_[i] = 1;
      ++chosen;
    }
  }
  for (std::size_t i = 0; i < spaced_.size() && chosen < max_points; ++i) {
    if (!selected_[i]) {
      selected_[i] = 1;
      ++chosen;
    }
  }
  for (std::size_t i = 0; i < spaced_.size(); ++i) {
    if (selected_[i]) {
      obstacles_.push_back(spaced_[i]);
      const Eigen::Vector2d& dir = kept_too_close_dir_[i];
      if (dir.x() != 0.0 || dir.y() != 0.0) {
        obstacle_kinds_.push_back(PointKind::kNearEnd);
      } else {
        obstacle_kinds_.push_back(isSideSurfaceSample(spaced_[i], cbf) ? PointKind::kSideSurface
                                                                       : PointKind::kSample);
      }
    }
  }
  counters_.points_out += obstacles_.size();
}

}  // namespace perception
}  // namespace iwander_cbmpc
