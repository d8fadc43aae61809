// Fusion of the walker's 2D LiDAR scans into the few obstacle points the CB-MPC sees (paper
// Sec. II-A: two LiDARs, points kept at least 0.10 m apart, the N_obs points nearest to the
// footprint). ROS-free: the ROS node converts sensor_msgs/LaserScan and the tf2 mount into the
// plain structs below.
//
// Frames and units: SI throughout (m, rad, s). A beam i of a scan has the angle
//   alpha_i = angle_min + i angle_increment
// in the sensor frame (x forward, z up, REP 103) and projects to the base frame (centre of the
// footprint, the frame of core/footprint_cbf.h) through the mount:
//   p = (m_x, m_y) + R(yaw) r (cos alpha_i, sin alpha_i),   z = m_z.
// The scan plane is taken as horizontal (the mounts only yaw); all fused points are planar.
//
// Range semantics, REP 117 (ROS-NOTES "Data semantics that matter for safety"):
//   NaN                         invalid measurement: dropped
//   +Inf                        no return within range: dropped
//   -Inf                        "too close to measure": an obstacle nearer than range_min, KEPT,
//                               placed at min(too_close_range, range_min) (default 1 mm) along
//                               the beam (its near end), thinned by beam angle
//                               (too_close_angular_spacing). Its far end, at range_min, is a
//                               surface point for the stopping guard (surfacePoints()): the
//                               obstacle is somewhere between, and a corner that only avoids the
//                               near end can drive into a surface a few cm ahead. The usual
//                               range_min <= r <= range_max filter drops it and with it the
//                               nearest obstacle. (Dropped only if range_min > max_range.)
//   finite, outside [range_min, min(range_max, max_range)]: dropped
// A malformed scan is rejected whole (never partly used) and counted under its ScanError.
//
// Thinning keeps real measured points, never voxel centroids: a centroid can sit up to half a
// voxel farther from the robot than the surface it stands for and so hides proximity. Per voxel
// the point nearest to the footprint is kept; then, in order of increasing clearance, a point is
// kept only if it is at least voxel_size from every point kept before it. Every kept pair is
// therefore >= voxel_size apart and the point nearest to the footprint is always kept, unmoved.
// Measured points and too-close near ends are binned and spaced apart only within their own
// kind: a near end stands for a beam's direction, not a surface, and must not hide the surface
// measured beside it.
//
// Of the thinned points, max_points go to the controller: first up to points_per_side of the
// nearest ones facing each side of the footprint (the side is the point's argmax face of
// core/footprint_cbf.h), then the nearest of the rest. Not in the paper, which hands over the
// N_obs nearest. Nearest-only let one surface take every slot: in the campaign a box 2.5 cm
// ahead filled all 20 (near thinning keeps its points 1 cm apart) while the walker slid
// sideways at 0.37 m/s toward a second box that entered the set 3 cm away, too late to stop.
//
// Each point handed over has a kind (core/types.h PointKind): a too-close near end, a measured
// sample, or a side-surface sample: a measured point beyond a corner of the footprint (two
// faces separate it) whose smaller face there is a side face (left or right), such that every
// surface point (surfacePoints(), unthinned) within voxel_size of it lies at least as far
// beyond that side face as the point itself, less side_surface_tolerance. Thinning keeps one
// point of a surface per voxel_size; a sample's kind says whether the surface it stands for
// reaches nearer to the side face's line nearby (a door jamb whose edge lies in front of the
// walker) or runs along it (a wall beside the walker). The controller lets either face of the
// corner hold a side-surface sample (core/footprint_cbf.h), so that the walker walks on beside
// a wall 2 cm from its side instead of creeping at gamma times its distance ahead. Not the
// front or back face: a wall across the front is one the walker slides along sideways, and
// there the same rule lifted the side face's cap on the slide; walkers then slid along a
// door's wall at the user's full 0.5 m/s and blindfolded users passed the opening (campaign:
// 156 instead of 171 of 173 doorways reached).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/settings_fields.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {
namespace perception {

/// sensor_msgs/LaserScan as plain data.
struct LaserScan {
  double angle_min = 0.0;        ///< angle of beam 0 [rad], sensor frame
  double angle_max = 0.0;        ///< angle of the last beam [rad]
  double angle_increment = 0.0;  ///< between beams [rad], must be > 0
  double time_increment = 0.0;   ///< between beams [s] (not used: no deskewing, see below)
  double scan_time = 0.0;        ///< between scans [s] (not used)
  double range_min = 0.0;        ///< [m]
  double range_max = 0.0;        ///< [m]
  std::vector<float> ranges;       ///< [m], REP 117 semantics (see the file comment)
  std::vector<float> intensities;  ///< empty, or one per range (only its size is checked)
  double stamp_s = 0.0;          ///< acquisition time [s]
};

/// The sensor frame in the base frame [m, m, m, rad]. The paper's walker: front-right and
/// rear-left corners, 0.30 m high, yaw -pi/2 and +pi/2 so that each LiDAR's 270 deg field
/// (-90 .. +180 deg of its own frame) looks away from the frame.
struct MountPose {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
};

/// An axis-aligned box in the base frame; points inside (bounds included) are the walker's own
/// frame struts or the user's legs, not obstacles. Bounds may be infinite (e.g. all heights).
struct SelfHitBox {
  Eigen::Vector3d min{0.0, 0.0, 0.0};  ///< [m]
  Eigen::Vector3d max{0.0, 0.0, 0.0};  ///< [m]
};

struct FusionSettings {
  /// Voxel edge and minimum distance between kept points [m] (paper: points >= 0.10 m apart).
  double voxel_size = 0.10;
  /// Points handed to the controller, N_obs (paper Sec. II-A; = ocp.max_obstacles).
  int max_points = 20;
  /// The footprint the points are ranked by (clearance, core/footprint_cbf.h).
  FootprintSettings footprint;
  /// Removed before thinning. Default none: the node configures the struts and the legs region.
  std::vector<SelfHitBox> self_hit_boxes;
  /// Returns beyond this range are dropped whatever range_max the sensor claims [m]. Not in the
  /// paper: its LiDARs reach 5 m, far more than a 2 s horizon at 1 m/s can bind.
  double max_range = 5.0;
  /// A mount farther than this from the base origin is rejected as a tf error [m]; together with
  /// max_range it bounds the voxel grid. Not in the paper: the walker's corners are 0.6 m away.
  double max_mount_offset = 2.0;
  /// Where a -Inf ("too close to measure") beam puts its obstacle along the beam: at
  /// min(too_close_range, range_min) from the sensor [m]. REP 117 only says the obstacle is
  /// nearer than range_min. With the paper's LiDARs on the footprint corners, the literal
  /// "at range_min" reading hid a box touching a corner in simulation (the fused point sat 2 cm
  /// out while the box was 0.8 mm away); 1 mm keeps the beam's direction and the proximity.
  /// Set it >= range_min for the literal reading.
  double too_close_range = 0.001;
  /// Points nearer than this to the footprint are thinned to near_spacing among themselves
  /// instead of voxel_size [m]. Not in the paper: at 0.10 m spacing a footprint corner facing a
  /// diagonal surface reaches up to about 5 cm between two points (seen in simulation with a
  /// box 45 deg to the left). near_distance = 0 restores plain thinning.
  double near_distance = 0.05;
  double near_spacing = 0.01;  ///< [m]
  /// Slots of max_points reserved for the nearest points facing each side of the footprint;
  /// 0 hands over the max_points nearest, as the paper does; at most max_points / 4 apply.
  int points_per_side = 4;
  /// Too-close points (-Inf beams) of one sensor are thinned by the angle between their beams
  /// instead of by distance [rad]. Not in the paper. All of them lie within too_close_range of
  /// the sensor, so distance thinning kept ONE of them and lost where the obstacle is: in
  /// simulation a wall 6 mm from the rear-left corner (inside range_min over a 170 deg fan of
  /// beams) was one point, and the corner slid past it into the wall. One point per this
  /// angle keeps the fan, so the corner cannot move toward any direction the sensor called
  /// too close.
  double too_close_angular_spacing = 0.26;
  /// A measured point beyond a footprint corner is a side-surface sample (file comment) when
  /// no surface point within voxel_size of it lies nearer than this to the smaller face's line
  /// than it does [m]. Not in the paper. Less than ocp.safety_margin, so that a neighbour
  /// stays outside the footprint while the sample rests at its floor on that face: 5 mm, the
  /// half margin, covers the simulated LiDAR's range noise (1 cm) on beams 20 deg or less
  /// from a wall beside the walker, the beams that reach past range_min there.
  double side_surface_tolerance = 0.005;
  /// A scan with more beams than this is rejected whole [-]. Not in the paper: its LiDARs have
  /// 1081 (270 deg at 0.25 deg); a scan of a million beams would take the control period.
  int max_beams = 4096;

  /// Every violated bound, keys as in core/settings.h ("voxel_size", "self_hit_boxes[1].max[2]"):
  /// the ranges of fusionSettingsFields(), then max_points, the footprint and the boxes.
  std::vector<SettingsViolation> validate() const;
  /// The bounds a walker with a person in it needs beyond validate() (core/safe_envelope.h):
  /// side_surface_tolerance below the controller's safety margin, else a neighbour of a
  /// side-surface sample resting at its floor could lie inside the footprint.
  std::vector<SettingsViolation> checkSafeEnvelope(double safety_margin) const;
};

/// The field table of FusionSettings' scalars (core/settings_fields.h), keys as the node's
/// fusion/* parameters without the prefix. max_points and footprint come from the controller's
/// settings; self_hit_boxes is read on its own.
const std::vector<SettingsField<FusionSettings>>& fusionSettingsFields();

/// Why addScan() rejected a scan. Checks run in this order; the first failing one is reported.
enum class ScanError : int {
  kOk = 0,                  ///< accepted
  kNonFiniteField,          ///< angle_min, angle_max, range_min, range_max or stamp_s not finite
  kBadAngleIncrement,       ///< angle_increment <= 0 or not finite
  kBadRangeLimits,          ///< range_min < 0 or range_min > range_max
  kEmptyRanges,             ///< no beam
  kTooManyBeams,            ///< more beams than FusionSettings::max_beams
  kRangeCountMismatch,      ///< ranges.size() differs by more than 1 from the angles' count
  kIntensityCountMismatch,  ///< intensities non-empty and of another size than ranges
  kInvalidMount,            ///< mount not finite or farther than max_mount_offset
};
constexpr int kScanErrorCount = 9;

const char* toString(ScanError error);

/// What one beam says (REP 117), judged against the scan's own limits.
enum class BeamReading {
  kReturn,       ///< finite, within [range_min, range_max]: a measured surface
  kTooClose,     ///< -Inf: an obstacle nearer than range_min
  kNoReturn,     ///< +Inf: nothing within range_max
  kInvalid,      ///< NaN: no measurement
  kOutOfLimits,  ///< finite outside [range_min, range_max]: a zero, a negative, a value beyond
                 ///< range_max; no REP 117 meaning, so no measurement either
};
BeamReading classifyBeam(float range, double range_min, double range_max);

/// Fraction of the beams that tell something about the surroundings: returns, too-close (-Inf)
/// and no-return (+Inf) beams. NaN and out-of-limits beams do not: a LiDAR that reads all
/// zeros (or all beyond range_max) sees nothing, and its scan is no evidence of free space.
/// 0 for no beam or limits that are not finite.
double validBeamFraction(const std::vector<float>& ranges, double range_min, double range_max);

/// Beams a scan's angles describe: floor((angle_max - angle_min) / angle_increment + 0.5) + 1.
/// Only meaningful for finite angles and angle_increment > 0.
double expectedBeamCount(const LaserScan& scan);

/// Cumulative since construction or resetCounters(); clear() does not touch them.
struct FusionCounters {
  std::uint64_t scans_accepted = 0;
  std::array<std::uint64_t, kScanErrorCount> scans_rejected{};  ///< by ScanError; [kOk] stays 0
  std::uint64_t beams = 0;         ///< beams of accepted scans
  std::uint64_t invalid = 0;       ///< NaN beams
  std::uint64_t no_return = 0;     ///< +Inf beams
  std::uint64_t too_close = 0;     ///< -Inf beams kept (as their near and far ends)
  std::uint64_t out_of_range = 0;  ///< finite beams outside the limits (-Inf: see file comment)
  std::uint64_t self_hits = 0;     ///< points inside a self-hit box
  std::uint64_t points_in = 0;     ///< points that entered thinning
  std::uint64_t points_out = 0;    ///< points returned by obstacles()

  std::uint64_t scansRejected() const;
};

/// Fuses the scans of one control period. Typical cycle: clear(); addScan() per LiDAR (with
/// its mount from tf); obstacles(). Not thread-safe. Buffers are sized in the constructor for
/// two 2048-beam scans; they grow once if more arrive and keep their capacity across clear().
/// The PCL voxel binning allocates inside PCL on each obstacles() run.
///
/// Not done: deskewing (time_increment). At 40 Hz a scan spans 25 ms: 2.5 cm of travel at
/// 1 m/s, a quarter of the point spacing.
class ScanFusion {
 public:
  /// Throws std::invalid_argument with describe(settings.validate()) on invalid settings.
  explicit ScanFusion(const FusionSettings& settings);
  ~ScanFusion();
  /// A moved-from ScanFusion may only be destroyed or assigned to.
  ScanFusion(ScanFusion&&) noexcept;
  ScanFusion& operator=(ScanFusion&&) noexcept;
  ScanFusion(const ScanFusion&) = delete;
  ScanFusion& operator=(const ScanFusion&) = delete;

  const FusionSettings& settings() const { return settings_; }

  /// Validates the scan and the mount, then projects every usable beam into the base frame and
  /// drops self hits. A rejected scan adds no point. Never throws (beyond bad_alloc).
  ScanError addScan(const LaserScan& scan, const MountPose& mount);

  /// What addScan() would say about the scan and the mount, without adding anything.
  ScanError check(const LaserScan& scan, const MountPose& mount) const;

  /// Forgets the points of this period (not the counters).
  void clear();

  /// At most max_points thinned points, nearest first, base frame [m]: the points_per_side
  /// nearest facing each side, then the nearest of the rest. Thinning runs here, and only when
  /// points were added since the last call.
  const PointList& obstacles();
  /// One entry per point of the last obstacles(): what it stands for (the file comment; the
  /// controller's face rule beyond a corner depends on it, core/footprint_cbf.h).
  const PointKinds& obstacleKinds() const { return obstacle_kinds_; }

  /// Every point that entered thinning (valid, self hits removed), base frame [m]: for RViz.
  const PointList& fused() const { return fused_; }
  /// Where a surface is or may be, unthinned, into `out`: the far end of every too-close beam
  /// (at range_min), then fused() without the too-close near ends. For the stopping guard,
  /// which must not lose a surface to thinning; the near ends only say which way a corner must
  /// not move, and the OCP's rows take care of them.
  void surfacePoints(PointList& out) const;

  /// Oldest stamp among the scans accepted since clear() [s]; NaN when there is none. The
  /// obstacle set is as old as its oldest scan.
  double oldestStamp() const { return oldest_stamp_s_; }
  int scansSinceClear() const { return scans_since_clear_; }

  const FusionCounters& counters() const { return counters_; }
  void resetCounters() { counters_ = FusionCounters(); }

 private:
  class VoxelBinner;  // the PCL part, kept out of this header

  /// (cos, sin) of every beam angle of one scan geometry, sensor frame: both LiDARs of a walker
  /// share one geometry, so the trigonometry runs once, not per scan.
  struct BeamDirections {
    double angle_min = 0.0;
    double angle_increment = 0.0;
    std::vector<Eigen::Vector2d> cos_sin;
  };

  const std::vector<Eigen::Vector2d>& beamDirections(const LaserScan& scan);
  bool isSelfHit(const Eigen::Vector3d& p) const;
  /// sign(c) c^2 for the clearance c of FootprintCbf::clearance: the same order, and no hypot
  /// (which took a fifth of the fusion time).
  double clearanceRank(const Point2& p) const;
  void thin();
  /// Whether the measured point p is a side-surface sample (the file comment).
  bool isSideSurfaceSample(const Point2& p, const FootprintCbf& cbf) const;

  FusionSettings settings_;
  std::unique_ptr<VoxelBinner> binner_;
  std::array<BeamDirections, 2> beam_directions_;
  std::size_t next_beam_directions_ = 0;  ///< slot replaced by the next new scan geometry
  PointList fused_;
  std::vector<double> rank_;  ///< clearanceRank(fused_[i]) [m^2]
  std::vector<int> voxel_of_point_;
  std::vector<int> nearest_in_voxel_;  ///< index into fused_ per voxel
  std::vector<std::pair<double, int>> candidates_;  ///< (rank, index into fused_)
  std::vector<bool> near_kept_;  ///< per kept obstacle: within near_distance
  /// Per fused point: the unit beam direction in the base frame for a too-close (-Inf) point,
  /// zero otherwise; and the same per kept obstacle.
  std::vector<Eigen::Vector2d> too_close_dir_;
  std::vector<Eigen::Vector2d> kept_too_close_dir_;
  /// The far end (at range_min) of every too-close beam, for surfacePoints() only.
  PointList far_ends_;
  PointList spaced_;                      ///< every thinned point, nearest first
  std::vector<double> spaced_rank_;       ///< its clearance rank
  std::vector<int> spaced_side_;          ///< its side (argmax face)
  std::vector<std::uint8_t> selected_;    ///< per spaced point: handed to the controller
  PointList obstacles_;
  PointKinds obstacle_kinds_;  // parallel to obstacles_
  bool thinned_ = true;
  double oldest_stamp_s_;
  int scans_since_clear_ = 0;
  FusionCounters counters_;
};

}  // namespace perception
}  // namespace iwander_cbmpc
