// Scan fusion: beams projected through a mount by hand, REP 117 range semantics, every malformed
// scan rejected whole under its own error, thinning that keeps real points >= voxel_size apart
// (the nearest one unmoved), self-hit boxes, selection of the N_obs nearest, merging, clear().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/perception/scan_fusion.h"

using iwander_cbmpc::FootprintCbf;
using iwander_cbmpc::Point2;
using iwander_cbmpc::PointKind;
using iwander_cbmpc::PointList;
using iwander_cbmpc::perception::BeamReading;
using iwander_cbmpc::perception::classifyBeam;
using iwander_cbmpc::perception::expectedBeamCount;
using iwander_cbmpc::perception::FusionSettings;
using iwander_cbmpc::perception::kScanErrorCount;
using iwander_cbmpc::perception::LaserScan;
using iwander_cbmpc::perception::MountPose;
using iwander_cbmpc::perception::ScanError;
using iwander_cbmpc::perception::ScanFusion;
using iwander_cbmpc::perception::SelfHitBox;
using iwander_cbmpc::perception::toString;
using iwander_cbmpc::perception::validBeamFraction;

namespace {

const float kNaNf = std::numeric_limits<float>::quiet_NaN();
const float kInff = std::numeric_limits<float>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
const double kPi = 3.14159265358979323846;

// The paper's mounts: front-right and rear-left corners of the 0.9 m x 0.8 m footprint.
const MountPose kFrontRight{0.45, -0.40, 0.30, -kPi / 2};
const MountPose kRearLeft{-0.45, 0.40, 0.30, kPi / 2};
const MountPose kOrigin{0.0, 0.0, 0.30, 0.0};

// A scan whose angles match its ranges exactly: beam i at angle_min + i increment.
LaserScan makeScan(double angle_min, double increment, const std::vector<float>& ranges,
                   double range_min = 0.05, double range_max = 5.0) {
  LaserScan scan;
  scan.angle_min = angle_min;
  scan.angle_increment = increment;
  const double last = ranges.empty() ? 0.0 : static_cast<double>(ranges.size() - 1);
  scan.angle_max = angle_min + increment * last;
  scan.range_min = range_min;
  scan.range_max = range_max;
  scan.time_increment = 1e-5;
  scan.scan_time = 0.025;
  scan.ranges = ranges;
  scan.stamp_s = 1234.5;
  return scan;
}

// One beam of length r straight ahead of a sensor at (x - r, y) with yaw 0: a point near (x, y).
ScanError addPoint(ScanFusion& fusion, double x, double y, float r = 0.5f) {
  return fusion.addScan(makeScan(0.0, 0.01, {r}), MountPose{x - r, y, 0.30, 0.0});
}

FusionSettings wideSettings() {
  FusionSettings settings;
  settings.max_mount_offset = 5.0;  // lets addPoint() place its sensor anywhere near the robot
  return settings;
}

void expectPoint(const Point2& p, double x, double y, double tolerance = 1e-12) {
  EXPECT_NEAR(p.x(), x, tolerance);
  EXPECT_NEAR(p.y(), y, tolerance);
}

}  // namespace

// ---- settings ----------------------------------------------------------------------------

TEST(FusionSettings, DefaultsArePaperValuesAndValid) {
  const FusionSettings settings;
  EXPECT_EQ(settings.voxel_size, 0.10);
  EXPECT_EQ(settings.max_points, 20);
  EXPECT_EQ(settings.footprint.half_length, 0.45);
  EXPECT_EQ(settings.footprint.half_width, 0.40);
  EXPECT_TRUE(settings.self_hit_boxes.empty());
  EXPECT_EQ(settings.max_range, 5.0);
  EXPECT_TRUE(settings.validate().empty());
}

TEST(FusionSettings, EachInvalidFieldIsReportedUnderItsKey) {
  struct Case {
    std::string key;
    std::function<void(FusionSettings&)> apply;
  };
  const std::vector<Case> cases = {
      {"voxel_size", [](FusionSettings& s) { s.voxel_size = 0.0; }},
      {"voxel_size", [](FusionSettings& s) { s.voxel_size = kNaN; }},
      {"voxel_size", [](FusionSettings& s) { s.voxel_size = -0.1; }},
      {"voxel_size", [](FusionSettings& s) { s.voxel_size = 1e-4; }},  // grid too large
      {"max_points", [](FusionSettings& s) { s.max_points = 0; }},
      {"max_points", [](FusionSettings& s) { s.max_points = 10001; }},
      {"footprint.half_length", [](FusionSettings& s) { s.footprint.half_length = 0.0; }},
      {"footprint.half_width", [](FusionSettings& s) { s.footprint.half_width = kInf; }},
      {"max_range", [](FusionSettings& s) { s.max_range = -1.0; }},
      {"max_range", [](FusionSettings& s) { s.max_range = kInf; }},
      {"max_mount_offset", [](FusionSettings& s) { s.max_mount_offset = -0.1; }},
      {"max_mount_offset", [](FusionSettings& s) { s.max_mount_offset = kNaN; }},
      {"max_beams", [](FusionSettings& s) { s.max_beams = 0; }},
      {"max_beams", [](FusionSettings& s) { s.max_beams = 65537; }},
      {"self_hit_boxes[1].max[0]",
       [](FusionSettings& s) {
         s.self_hit_boxes.resize(2);
         s.self_hit_boxes[1].min.x() = 1.0;  // min > max
       }},
      {"self_hit_boxes[0].min[0]",
       [](FusionSettings& s) {
         s.self_hit_boxes.resize(1);
         s.self_hit_boxes[0].min.x() = -0.53;  // 8 cm behind the rear face: a blind zone
       }},
      {"self_hit_boxes[0].max[1]",
       [](FusionSettings& s) {
         s.self_hit_boxes.resize(1);
         s.self_hit_boxes[0].max.y() = 0.41;  // 1 cm past the left face
       }},
      {"self_hit_boxes[0].min[2]",
       [](FusionSettings& s) {
         s.self_hit_boxes.resize(1);
         s.self_hit_boxes[0].min.z() = kNaN;
       }},
  };
  for (const auto& c : cases) {
    FusionSettings settings;
    c.apply(settings);
    const auto violations = settings.validate();
    ASSERT_EQ(violations.size(), 1u) << c.key;
    EXPECT_EQ(violations[0].key, c.key);
    EXPECT_THROW(ScanFusion{settings}, std::invalid_argument) << c.key;
  }
}

TEST(FusionSettings, TheSafeEnvelopeKeepsTheSideSurfaceToleranceBelowTheSafetyMargin) {
  FusionSettings settings;
  EXPECT_TRUE(settings.checkSafeEnvelope(0.01).empty());  // 5 mm < 1 cm
  settings.side_surface_tolerance = 0.01;
  const auto outside = settings.checkSafeEnvelope(0.01);
  ASSERT_EQ(outside.size(), 1u);
  EXPECT_EQ(outside[0].key, "side_surface_tolerance");
  EXPECT_TRUE(settings.validate().empty());  // a research setting, not a walker's
}

TEST(FusionSettings, InfiniteBoxBoundsAreAllowed) {
  FusionSettings settings;
  settings.self_hit_boxes.push_back({{0.0, 0.0, -kInf}, {0.1, 0.1, kInf}});
  EXPECT_TRUE(settings.validate().empty());
}

// ---- projection and REP 117 --------------------------------------------------------------

TEST(BeamReading, Rep117AgainstTheScansLimits) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(classifyBeam(1.0f, 0.06, 5.0), BeamReading::kReturn);
  // Limits included; a message carries them as float32, as the ranges.
  EXPECT_EQ(classifyBeam(0.06f, 0.06f, 5.0f), BeamReading::kReturn);
  EXPECT_EQ(classifyBeam(5.0f, 0.06, 5.0), BeamReading::kReturn);
  EXPECT_EQ(classifyBeam(-inf, 0.06, 5.0), BeamReading::kTooClose);
  EXPECT_EQ(classifyBeam(inf, 0.06, 5.0), BeamReading::kNoReturn);
  EXPECT_EQ(classifyBeam(std::nanf(""), 0.06, 5.0), BeamReading::kInvalid);
  EXPECT_EQ(classifyBeam(0.0f, 0.06, 5.0), BeamReading::kOutOfLimits);
  EXPECT_EQ(classifyBeam(0.05f, 0.06, 5.0), BeamReading::kOutOfLimits);
  EXPECT_EQ(classifyBeam(-1.0f, 0.06, 5.0), BeamReading::kOutOfLimits);
  EXPECT_EQ(classifyBeam(5.01f, 0.06, 5.0), BeamReading::kOutOfLimits);
  EXPECT_EQ(classifyBeam(1.0f, std::nan(""), 5.0), BeamReading::kOutOfLimits);
}

TEST(BeamReading, ValidFractionCountsWhatTheSensorMeasured) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(validBeamFraction({}, 0.06, 5.0), 0.0);
  EXPECT_EQ(validBeamFraction(std::vector<float>(1081, 0.0f), 0.06, 5.0), 0.0);   // all zeros
  EXPECT_EQ(validBeamFraction(std::vector<float>(1081, -2.0f), 0.06, 5.0), 0.0);  // negative
  EXPECT_EQ(validBeamFraction(std::vector<float>(1081, 9.0f), 0.06, 5.0), 0.0);   // > max
  EXPECT_EQ(validBeamFraction(std::vector<float>(8, inf), 0.06, 5.0), 1.0);       // open space
  EXPECT_DOUBLE_EQ(validBeamFraction({1.0f, -inf, inf, std::nanf(""), 0.0f, 7.0f, 2.0f, 3.0f},
                                     0.06, 5.0),
                   5.0 / 8.0);
  EXPECT_EQ(validBeamFraction({1.0f, 2.0f}, 0.06, std::numeric_limits<double>::infinity()), 0.0);
}

TEST(ScanFusion, ExpectedBeamCountByHand) {
  // 1.0 / 0.25 + 0.5 = 4.5 -> 4, + 1 = 5 beams; 1.0 / 0.3 + 0.5 = 3.83 -> 3, + 1 = 4.
  EXPECT_EQ(expectedBeamCount(makeScan(0.0, 0.25, std::vector<float>(5, 1.0f))), 5.0);
  LaserScan scan = makeScan(0.0, 0.3, std::vector<float>(4, 1.0f));
  scan.angle_max = 1.0;
  EXPECT_EQ(expectedBeamCount(scan), 4.0);
  // The paper's LiDAR: -90 .. +180 deg in 0.25 deg steps, 270 / 0.25 + 1 = 1081 beams.
  scan.angle_min = -kPi / 2;
  scan.angle_max = kPi;
  scan.angle_increment = 0.25 * kPi / 180.0;
  EXPECT_EQ(expectedBeamCount(scan), 1081.0);
}

TEST(ScanFusion, BeamsProjectThroughTheFrontRightMount) {
  ScanFusion fusion{FusionSettings()};
  // Yaw -90 deg: sensor +x looks along base -y, sensor +y along base +x.
  //   beam 0 deg,   r = 1.0: (0.45, -0.40) + (0, -1.0)  = (0.45, -1.40)
  //   beam 90 deg,  r = 2.0: (0.45, -0.40) + (2.0, 0)   = (2.45, -0.40)
  //   beam 180 deg, r = 0.5: (0.45, -0.40) + (0, 0.5)   = (0.45, 0.10)
  ASSERT_EQ(fusion.addScan(makeScan(0.0, kPi / 2, {1.0f, 2.0f, 0.5f}), kFrontRight),
            ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 3u);
  expectPoint(fusion.fused()[0], 0.45, -1.40);
  expectPoint(fusion.fused()[1], 2.45, -0.40);
  expectPoint(fusion.fused()[2], 0.45, 0.10);
}

TEST(ScanFusion, BeamsProjectThroughARotatedTranslatedMount) {
  FusionSettings settings = wideSettings();
  ScanFusion fusion{settings};
  // Mount (1, 2), yaw 30 deg. Beam -30 deg, r = 1: base angle 0 -> (2, 2). Beam +60 deg, r = 2:
  // base angle 90 deg -> (1, 4). Beam 150 deg, r = 0.5: base angle 180 deg -> (0.5, 2).
  const MountPose mount{1.0, 2.0, 0.0, kPi / 6};
  ASSERT_EQ(fusion.addScan(makeScan(-kPi / 6, kPi / 2, {1.0f, 2.0f, 0.5f}), mount),
            ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 3u);
  expectPoint(fusion.fused()[0], 2.0, 2.0);
  expectPoint(fusion.fused()[1], 1.0, 4.0);
  expectPoint(fusion.fused()[2], 0.5, 2.0);
}

TEST(ScanFusion, MinusInfinityIsAnObstacleNextToTheSensor) {
  ScanFusion fusion{FusionSettings()};
  // Beam 0 deg of the front-right sensor points along base -y. The obstacle is nearer than
  // range_min = 0.1; the default too_close_range puts it 1 mm out along the beam, at
  // (0.45, -0.401): 1 mm from the right face, not range_min.
  ASSERT_EQ(fusion.addScan(makeScan(0.0, kPi / 2, {-kInff, 3.0f}, 0.1, 5.0), kFrontRight),
            ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 2u);
  expectPoint(fusion.fused()[0], 0.45, -0.401);
  EXPECT_EQ(fusion.counters().too_close, 1u);
  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), 2u);
  expectPoint(obstacles[0], 0.45, -0.401);  // and it is the nearest one
  // Each obstacle says whether it is such a near end (the controller's faces depend on it).
  ASSERT_EQ(fusion.obstacleKinds().size(), obstacles.size());
  EXPECT_EQ(fusion.obstacleKinds()[0], PointKind::kNearEnd);
  EXPECT_EQ(fusion.obstacleKinds()[1], PointKind::kSample);
  // The stopping guard's surface points: the far end, range_min out (the obstacle is somewhere
  // between the two ends), and the measured point; not the near end.
  PointList surface;
  fusion.surfacePoints(surface);
  ASSERT_EQ(surface.size(), 2u);
  expectPoint(surface[0], 0.45, -0.50);
  expectPoint(surface[1], 3.45, -0.40);
}

TEST(ScanFusion, ATooCloseNearEndDoesNotHideTheSurfaceBesideIt) {
  // Front-right sensor: beam 0 (base -y) too close, beam 90 deg (base +x, straight ahead)
  // 6 cm out: a surface 6 cm ahead of the corner, 0 cm inside the right face's line. The near
  // end sits 6 cm from it, closer than voxel_size: a near end stands for a beam's direction,
  // not a surface, so the surface ahead is kept.
  ScanFusion fusion{FusionSettings()};
  ASSERT_EQ(fusion.addScan(makeScan(0.0, kPi / 2, {-kInff, 0.06f}, 0.02, 5.0), kFrontRight),
            ScanError::kOk);
  const PointList& obstacles = fusion.obstacles();
  bool ahead = false;
  for (const Point2& p : obstacles) ahead = ahead || (std::abs(p.x() - 0.51) < 1e-6 && std::abs(p.y() + 0.40) < 1e-6);
  EXPECT_TRUE(ahead) << obstacles.size() << " obstacles";
}

// The kind of the point kept 11 cm ahead of the front-right corner and 2.1 cm beside the
// right face's line, P = (0.56, -0.421), with the other points given added.
PointKind kindOfCornerSample(const std::vector<Point2>& others, ScanFusion& fusion) {
  addPoint(fusion, 0.56, -0.421);
  for (const Point2& q : others) addPoint(fusion, q.x(), q.y());
  const PointList& obstacles = fusion.obstacles();
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if ((obstacles[i] - Point2(0.56, -0.421)).norm() < 1e-9) return fusion.obstacleKinds()[i];
  }
  ADD_FAILURE() << "P was not kept";
  return PointKind::kNearEnd;
}

TEST(ScanFusion, ASampleOfAWallAlongTheSideBeyondACornerIsASideSurface) {
  ScanFusion fusion{wideSettings()};
  // The wall runs on along the right face's line; 1.9 cm is within the 5 mm tolerance of 2.1.
  EXPECT_EQ(kindOfCornerSample({{0.60, -0.421}, {0.64, -0.419}, {0.655, -0.421}}, fusion),
            PointKind::kSideSurface);
  // Thinning kept P alone of them: each other point is within voxel_size of it.
  EXPECT_EQ(fusion.obstacles().size(), 1u);
}

TEST(ScanFusion, ASampleOfASurfaceReachingTowardTheLaneIsNoSideSurface) {
  // A door jamb: 6.75 cm from P its surface is 1 cm inside the right face's line, in front of
  // the walker, and thinning dropped that point for P.
  ScanFusion jamb{wideSettings()};
  EXPECT_EQ(kindOfCornerSample({{0.62, -0.39}}, jamb), PointKind::kSample);
  EXPECT_EQ(jamb.obstacles().size(), 1u);
  // 1.5 cm beside the line: 6 mm nearer than P, beyond the 5 mm tolerance.
  ScanFusion skewed{wideSettings()};
  EXPECT_EQ(kindOfCornerSample({{0.64, -0.415}}, skewed), PointKind::kSample);
  // The same point farther than voxel_size from P does not count.
  ScanFusion far{wideSettings()};
  EXPECT_EQ(kindOfCornerSample({{0.70, -0.39}}, far), PointKind::kSideSurface);
  // Where a surface may be counts too: the far end (at range_min) of a too-close beam straight
  // ahead of the front-right LiDAR, (0.51, -0.40), 5.4 cm from P on the right face's line.
  ScanFusion too_close{FusionSettings()};
  ASSERT_EQ(too_close.addScan(makeScan(kPi / 2, 0.01, {-kInff}, 0.06, 5.0), kFrontRight),
            ScanError::kOk);
  too_close.addScan(makeScan(0.0, 0.01, {0.5f}), MountPose{0.06, -0.421, 0.30, 0.0});
  const PointList& obstacles = too_close.obstacles();
  ASSERT_EQ(obstacles.size(), 2u);
  expectPoint(obstacles[1], 0.56, -0.421, 1e-9);
  EXPECT_EQ(too_close.obstacleKinds()[0], PointKind::kNearEnd);
  EXPECT_EQ(too_close.obstacleKinds()[1], PointKind::kSample);
  // A tolerance of 0.1 m forgives the jamb (tolerance is a setting of its own).
  FusionSettings loose = wideSettings();
  loose.side_surface_tolerance = 0.1;
  ScanFusion forgiving{loose};
  EXPECT_EQ(kindOfCornerSample({{0.62, -0.39}}, forgiving), PointKind::kSideSurface);
}

TEST(ScanFusion, OnlyPointsBeyondACornerAreSideSurfaces) {
  ScanFusion fusion{wideSettings()};
  // Beside the right face (one face separates it) and ahead of the front face: samples.
  addPoint(fusion, 0.30, -0.43);
  addPoint(fusion, 0.60, 0.0);
  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), 2u);
  EXPECT_EQ(fusion.obstacleKinds()[0], PointKind::kSample);
  EXPECT_EQ(fusion.obstacleKinds()[1], PointKind::kSample);
}

TEST(ScanFusion, AWallAlongTheFrontFaceBeyondACornerIsNoSideSurface) {
  // A straight wall 1.2 cm ahead of the front face, sampled 11 cm to the right of the
  // front-right corner, (0.462, -0.51): the front face is the smaller one there. The same
  // wall along the right face, (0.56, -0.412), is a side surface.
  ScanFusion ahead{wideSettings()};
  addPoint(ahead, 0.462, -0.51);
  addPoint(ahead, 0.462, -0.55);
  addPoint(ahead, 0.462, -0.59);
  ASSERT_EQ(ahead.obstacles().size(), 1u);
  EXPECT_EQ(ahead.obstacleKinds()[0], PointKind::kSample);
  ScanFusion beside{wideSettings()};
  addPoint(beside, 0.56, -0.412);
  addPoint(beside, 0.60, -0.412);
  addPoint(beside, 0.64, -0.412);
  ASSERT_EQ(beside.obstacles().size(), 1u);
  EXPECT_EQ(beside.obstacleKinds()[0], PointKind::kSideSurface);
}

TEST(ScanFusion, MinusInfinityAtRangeMinWhenAskedForTheLiteralReading) {
  FusionSettings settings;
  settings.too_close_range = 1.0;  // >= range_min: REP 117 read literally
  ScanFusion fusion(settings);
  ASSERT_EQ(fusion.addScan(makeScan(0.0, kPi / 2, {-kInff, 3.0f}, 0.1, 5.0), kFrontRight),
            ScanError::kOk);
  expectPoint(fusion.fused()[0], 0.45, -0.50);
  PointList surface;
  fusion.surfacePoints(surface);
  ASSERT_EQ(surface.size(), 2u);  // the point is its own far end
  expectPoint(surface[0], 0.45, -0.50);
}

TEST(ScanFusion, NaNAndPlusInfinityAreDropped) {
  ScanFusion fusion{FusionSettings()};
  ASSERT_EQ(fusion.addScan(makeScan(0.0, kPi / 2, {kNaNf, kInff, 1.0f}), kOrigin),
            ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 1u);
  expectPoint(fusion.fused()[0], -1.0, 0.0);  // beam 2, at 180 deg
  EXPECT_EQ(fusion.counters().invalid, 1u);
  EXPECT_EQ(fusion.counters().no_return, 1u);
  EXPECT_EQ(fusion.counters().beams, 3u);
}

TEST(ScanFusion, AScanOfOnlyNaNIsAcceptedWithNoPoint) {
  ScanFusion fusion{FusionSettings()};
  EXPECT_EQ(fusion.addScan(makeScan(0.0, 0.1, std::vector<float>(10, kNaNf)), kOrigin),
            ScanError::kOk);
  EXPECT_TRUE(fusion.fused().empty());
  EXPECT_TRUE(fusion.obstacles().empty());
  EXPECT_EQ(fusion.counters().scans_accepted, 1u);
}

TEST(ScanFusion, RangesOutsideTheLimitsAreDroppedBoundsIncluded) {
  FusionSettings settings;
  settings.max_range = 3.0;  // clamps the sensor's range_max of 5 m
  ScanFusion fusion{settings};
  // range_min 0.1, range_max 5: 0.05 below, 0.1 at the bound (kept), 3.0 at the clamp (kept),
  // 4.0 inside range_max but beyond max_range, 5.5 beyond range_max.
  const std::vector<float> ranges = {0.05f, 0.1f, 3.0f, 4.0f, 5.5f};
  ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.5, ranges, 0.1, 5.0), kOrigin), ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 2u);
  expectPoint(fusion.fused()[0], 0.1f * std::cos(0.5), 0.1f * std::sin(0.5));
  expectPoint(fusion.fused()[1], 3.0 * std::cos(1.0), 3.0 * std::sin(1.0));
  EXPECT_EQ(fusion.counters().out_of_range, 3u);
}

// ---- malformed scans ---------------------------------------------------------------------

TEST(ScanFusion, EachMalformedKindIsRejectedWholeUnderItsOwnError) {
  struct Case {
    const char* what;
    ScanError error;
    std::function<void(LaserScan&, MountPose&)> apply;
  };
  const std::vector<Case> cases = {
      {"empty ranges", ScanError::kEmptyRanges,
       [](LaserScan& s, MountPose&) { s.ranges.clear(); }},
      {"2 ranges too many", ScanError::kRangeCountMismatch,
       [](LaserScan& s, MountPose&) { s.ranges.resize(s.ranges.size() + 2, 1.0f); }},
      {"2 ranges too few", ScanError::kRangeCountMismatch,
       [](LaserScan& s, MountPose&) { s.ranges.resize(s.ranges.size() - 2); }},
      {"angle_max before angle_min", ScanError::kRangeCountMismatch,
       [](LaserScan& s, MountPose&) { s.angle_max = s.angle_min - 1.0; }},
      {"angle_increment 0", ScanError::kBadAngleIncrement,
       [](LaserScan& s, MountPose&) { s.angle_increment = 0.0; }},
      {"angle_increment < 0", ScanError::kBadAngleIncrement,
       [](LaserScan& s, MountPose&) { s.angle_increment = -0.1; }},
      {"angle_increment NaN", ScanError::kBadAngleIncrement,
       [](LaserScan& s, MountPose&) { s.angle_increment = kNaN; }},
      {"angle_increment inf", ScanError::kBadAngleIncrement,
       [](LaserScan& s, MountPose&) { s.angle_increment = kInf; }},
      {"angle_min NaN", ScanError::kNonFiniteField,
       [](LaserScan& s, MountPose&) { s.angle_min = kNaN; }},
      {"angle_max inf", ScanError::kNonFiniteField,
       [](LaserScan& s, MountPose&) { s.angle_max = kInf; }},
      {"range_min NaN", ScanError::kNonFiniteField,
       [](LaserScan& s, MountPose&) { s.range_min = kNaN; }},
      {"range_max inf", ScanError::kNonFiniteField,
       [](LaserScan& s, MountPose&) { s.range_max = kInf; }},
      {"stamp NaN", ScanError::kNonFiniteField,
       [](LaserScan& s, MountPose&) { s.stamp_s = kNaN; }},
      {"range_min > range_max", ScanError::kBadRangeLimits,
       [](LaserScan& s, MountPose&) { s.range_min = 6.0; }},
      {"range_min < 0", ScanError::kBadRangeLimits,
       [](LaserScan& s, MountPose&) { s.range_min = -0.01; }},
      {"intensities 1 short", ScanError::kIntensityCountMismatch,
       [](LaserScan& s, MountPose&) { s.intensities.assign(s.ranges.size() - 1, 100.0f); }},
      {"intensities 1 long", ScanError::kIntensityCountMismatch,
       [](LaserScan& s, MountPose&) { s.intensities.assign(s.ranges.size() + 1, 100.0f); }},
      {"more beams than max_beams", ScanError::kTooManyBeams,
       [](LaserScan& s, MountPose&) { s = makeScan(-0.5, 1e-4, std::vector<float>(4097, 1.5f)); }},
      {"mount yaw NaN", ScanError::kInvalidMount,
       [](LaserScan&, MountPose& m) { m.yaw = kNaN; }},
      {"mount z inf", ScanError::kInvalidMount, [](LaserScan&, MountPose& m) { m.z = kInf; }},
      {"mount 2.5 m away", ScanError::kInvalidMount,
       [](LaserScan&, MountPose& m) { m.x = 2.5; }},
  };
  std::set<std::string> names;
  for (const auto& c : cases) {
    ScanFusion fusion{FusionSettings()};
    // A good scan first: the bad one must add nothing to what is there.
    ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.1, std::vector<float>(11, 1.0f)), kOrigin),
              ScanError::kOk);
    const std::size_t before = fusion.fused().size();
    LaserScan scan = makeScan(-0.5, 0.1, std::vector<float>(11, 1.5f));
    MountPose mount = kFrontRight;
    c.apply(scan, mount);
    EXPECT_EQ(fusion.addScan(scan, mount), c.error) << c.what;
    EXPECT_EQ(fusion.fused().size(), before) << c.what;
    EXPECT_EQ(fusion.counters().scans_rejected[static_cast<int>(c.error)], 1u) << c.what;
    EXPECT_EQ(fusion.counters().scansRejected(), 1u) << c.what;
    EXPECT_EQ(fusion.counters().scans_accepted, 1u) << c.what;
    EXPECT_EQ(fusion.counters().beams, 11u) << c.what;
    EXPECT_EQ(fusion.scansSinceClear(), 1) << c.what;
    names.insert(toString(c.error));
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kScanErrorCount - 1));  // one per error
  EXPECT_EQ(names.count(toString(ScanError::kOk)), 0u);
}

TEST(ScanFusion, OneBeamMoreOrLessThanTheAnglesSayIsTolerated) {
  ScanFusion fusion{FusionSettings()};
  LaserScan scan = makeScan(0.0, 0.1, std::vector<float>(11, 1.0f));
  scan.ranges.push_back(1.0f);
  EXPECT_EQ(fusion.addScan(scan, kOrigin), ScanError::kOk);
  scan.ranges.resize(10);
  EXPECT_EQ(fusion.addScan(scan, kOrigin), ScanError::kOk);
}

TEST(ScanFusion, IntensitiesOfTheRightLengthOrNoneAreAccepted) {
  ScanFusion fusion{FusionSettings()};
  LaserScan scan = makeScan(0.0, 0.1, std::vector<float>(11, 1.0f));
  EXPECT_EQ(fusion.addScan(scan, kOrigin), ScanError::kOk);
  scan.intensities.assign(11, 50.0f);
  EXPECT_EQ(fusion.addScan(scan, kOrigin), ScanError::kOk);
  scan.intensities.resize(3);
  EXPECT_EQ(fusion.addScan(scan, kOrigin), ScanError::kIntensityCountMismatch);
  EXPECT_EQ(fusion.counters().scans_accepted, 2u);
  EXPECT_EQ(fusion.counters().scans_rejected[static_cast<int>(
                ScanError::kIntensityCountMismatch)], 1u);
  EXPECT_EQ(fusion.fused().size(), 22u);
}

// ---- thinning and selection --------------------------------------------------------------

TEST(ScanFusion, ThinningHandComputed) {
  FusionSettings settings = wideSettings();
  ScanFusion fusion{settings};
  // A (1.00, 0) clearance 0.55; B (1.06, 0) 0.61 but 0.06 from A; C (1.12, 0) 0.67, 0.12 from
  // A; D (0, 0.96) 0.56. Kept nearest first: A, D, C.
  addPoint(fusion, 1.06, 0.0);
  addPoint(fusion, 1.12, 0.0);
  addPoint(fusion, 0.0, 0.96);
  addPoint(fusion, 1.00, 0.0);
  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), 3u);
  expectPoint(obstacles[0], 1.00, 0.0);
  expectPoint(obstacles[1], 0.0, 0.96);
  expectPoint(obstacles[2], 1.12, 0.0);
}

TEST(ScanFusion, DenseLineIsThinnedToVoxelSpacingKeepingTheNearestPointUnmoved) {
  FusionSettings settings;
  settings.max_points = 1000;  // see the whole thinned set
  ScanFusion fusion{settings};
  // A sensor at the origin facing a wall at x = 1.05 over +-0.5 rad (beams 1 mm apart on the
  // wall) with one bump: the beam at exactly 0 rad hits x = 1.01. The bump shares its voxel
  // [1.0, 1.1) x [0, 0.1) with wall points, so a centroid would sit near x = 1.045; the kept
  // point must be the measured one, bit for bit.
  const double increment = std::ldexp(1.0, -10);  // exact: beam 512 is at exactly 0 rad
  std::vector<float> ranges(1025);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double angle = -0.5 + static_cast<double>(i) * increment;
    ranges[i] = static_cast<float>(1.05 / std::cos(angle));
  }
  ranges[512] = 1.01f;
  ASSERT_EQ(fusion.addScan(makeScan(-0.5, increment, ranges), kOrigin), ScanError::kOk);
  ASSERT_EQ(fusion.fused().size(), 1025u);

  const PointList& kept = fusion.obstacles();
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(kept[0].x(), static_cast<double>(1.01f));
  EXPECT_EQ(kept[0].y(), 0.0);
  EXPECT_EQ(kept[0], fusion.fused()[512]);
  // Every pair >= voxel_size apart.
  for (std::size_t i = 0; i < kept.size(); ++i) {
    for (std::size_t j = i + 1; j < kept.size(); ++j) {
      EXPECT_GE((kept[i] - kept[j]).norm(), 0.10) << i << " " << j;
    }
  }
  // No hole: every fused point lies within a voxel diagonal plus the spacing of a kept point
  // (its voxel's representative was kept or lost to a kept point within 0.10 m).
  const double reach = 0.10 * std::sqrt(2.0) + 0.10;
  for (const Point2& p : fusion.fused()) {
    double nearest = kInf;
    for (const Point2& q : kept) nearest = std::min(nearest, (p - q).norm());
    EXPECT_LE(nearest, reach);
  }
  // The wall spans 2 * 1.05 tan(0.5) = 1.147 m: at most 12 points 0.10 m apart fit on it.
  EXPECT_GE(kept.size(), 6u);
  EXPECT_LE(kept.size(), 12u);
  EXPECT_EQ(fusion.counters().points_in, 1025u);
  EXPECT_EQ(fusion.counters().points_out, kept.size());
}

TEST(ScanFusion, SelectionReturnsTheMaxPointsNearestNearestFirst) {
  FusionSettings settings = wideSettings();
  ASSERT_EQ(settings.max_points, 20);
  ScanFusion fusion{settings};
  // 30 points ahead on the x axis, x_k = 0.5 + 0.15 k (clearance 0.05 + 0.15 k), 0.15 m apart,
  // added in a scrambled order (7 k mod 30 visits every k once).
  for (int n = 0; n < 30; ++n) {
    const int k = (7 * n) % 30;
    ASSERT_EQ(addPoint(fusion, 0.5 + 0.15 * k, 0.0), ScanError::kOk);
  }
  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), 20u);
  for (int k = 0; k < 20; ++k) expectPoint(obstacles[k], 0.5 + 0.15 * k, 0.0);
}

TEST(ScanFusion, EachSideKeepsItsReserveWhenOneSurfaceIsNearer) {
  // A box face 2.5 cm ahead (81 points, kept 1 cm apart: near thinning) and three points of a
  // second box 6 cm off the right face. Nearest-only selection gives all 20 slots to the face
  // ahead; with the side reserve the right-hand box is handed over too. (Seen in the campaign:
  // the walker slid sideways toward such a box, which entered the set 3 cm away, too late.)
  const auto scene = [](ScanFusion& fusion) {
    for (int i = 0; i <= 80; ++i) {
      ASSERT_EQ(addPoint(fusion, 0.475, -0.4 + 0.01 * i, 0.3f), ScanError::kOk);
    }
    for (const double x : {-0.15, 0.0, 0.15}) {
      ASSERT_EQ(addPoint(fusion, x, -0.46, 0.3f), ScanError::kOk);
    }
  };
  const auto rightHandPoints = [](const PointList& points) {
    return std::count_if(points.begin(), points.end(),
                         [](const Point2& p) { return p.y() < -0.45; });
  };
  FusionSettings settings = wideSettings();
  ASSERT_EQ(settings.points_per_side, 4);
  ScanFusion balanced(settings);
  scene(balanced);
  const PointList& kept = balanced.obstacles();
  ASSERT_EQ(kept.size(), 20u);
  EXPECT_EQ(rightHandPoints(kept), 3);
  const FootprintCbf cbf(settings.footprint);
  for (std::size_t k = 1; k < kept.size(); ++k) {
    EXPECT_LE(cbf.clearance(kept[k - 1]), cbf.clearance(kept[k]) + 1e-12) << "nearest first";
  }

  settings.points_per_side = 0;  // the paper's N_obs nearest
  ScanFusion nearest_only(settings);
  scene(nearest_only);
  EXPECT_EQ(nearest_only.obstacles().size(), 20u);
  EXPECT_EQ(rightHandPoints(nearest_only.obstacles()), 0);

  settings.points_per_side = -1;
  EXPECT_FALSE(settings.validate().empty());
}

TEST(ScanFusion, MatchesABruteForceReferenceOnScatteredPoints) {
  FusionSettings settings;
  settings.max_points = 60;
  settings.near_distance = 0.0;  // plain voxel thinning; the near rule has its own test below
  ScanFusion fusion{settings};
  // Both paper mounts and one at the centre (its short beams end inside the footprint), ranges
  // scattered over 0.02 .. 4 m by a fixed LCG: points inside, beside and far from the footprint,
  // many sharing voxels.
  std::uint32_t state = 12345u;
  const auto uniform = [&state]() {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  for (const MountPose& mount : {kFrontRight, kRearLeft, kOrigin}) {
    std::vector<float> ranges(1081);
    for (float& r : ranges) r = static_cast<float>(0.02 + 3.98 * uniform());
    ASSERT_EQ(fusion.addScan(makeScan(-kPi / 2, 0.25 * kPi / 180.0, ranges, 0.02, 5.0), mount),
              ScanError::kOk);
  }
  const PointList& fused = fusion.fused();
  ASSERT_EQ(fused.size(), 3u * 1081u);

  // Reference, the definition written out: bins as PCL computes them (float), per bin the point
  // of least FootprintCbf::clearance, then greedy spacing in order of clearance.
  const FootprintCbf cbf(settings.footprint);
  const float inverse_leaf = 1.0f / static_cast<float>(settings.voxel_size);
  std::map<std::pair<int, int>, int> nearest_in_bin;
  for (int i = 0; i < static_cast<int>(fused.size()); ++i) {
    const std::pair<int, int> bin(
        static_cast<int>(std::floor(static_cast<float>(fused[i].x()) * inverse_leaf)),
        static_cast<int>(std::floor(static_cast<float>(fused[i].y()) * inverse_leaf)));
    const auto it = nearest_in_bin.find(bin);
    if (it == nearest_in_bin.end()) {
      nearest_in_bin.emplace(bin, i);
    } else if (cbf.clearance(fused[i]) < cbf.clearance(fused[it->second])) {
      it->second = i;
    }
  }
  std::vector<std::pair<double, int>> order;
  for (const auto& entry : nearest_in_bin) {
    order.emplace_back(cbf.clearance(fused[entry.second]), entry.second);
  }
  std::sort(order.begin(), order.end());
  PointList expected;
  for (const auto& [clearance, i] : order) {
    bool spaced = true;
    for (const Point2& q : expected) spaced = spaced && (fused[i] - q).norm() >= 0.10;
    if (spaced && expected.size() < 60u) expected.push_back(fused[i]);
  }

  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(obstacles[k], expected[k]) << "obstacle " << k;
  }
  EXPECT_LT(cbf.clearance(obstacles.front()), 0.0);  // the scene does reach inside
}

TEST(ScanFusion, PointsNearTheFootprintAreThinnedFiner) {
  // A dense line of points 2 cm in front of the front face (inside near_distance = 5 cm) and a
  // dense line 30 cm out: near points are kept 1 cm apart (a footprint corner cannot slip
  // between them), far ones 10 cm apart as usual.
  FusionSettings settings = wideSettings();
  settings.max_points = 200;
  ScanFusion fusion(settings);
  for (int i = 0; i <= 80; ++i) {
    const double y = -0.4 + 0.01 * i;
    ASSERT_EQ(addPoint(fusion, 0.47, y, 0.3f), ScanError::kOk);
    ASSERT_EQ(addPoint(fusion, 0.75, y, 0.3f), ScanError::kOk);
  }
  const PointList& obstacles = fusion.obstacles();
  int near = 0;
  int far = 0;
  for (const Point2& p : obstacles) (p.x() < 0.5 ? near : far) += 1;
  EXPECT_GE(near, 60) << "near points thinned to 1 cm, not 10 cm";
  EXPECT_LE(far, 9) << "far points keep the 10 cm spacing";
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    for (std::size_t j = i + 1; j < obstacles.size(); ++j) {
      const bool both_near = obstacles[i].x() < 0.5 && obstacles[j].x() < 0.5;
      EXPECT_GE((obstacles[i] - obstacles[j]).norm(), both_near ? 0.01 - 1e-9 : 0.10 - 1e-9);
    }
  }
}

TEST(ScanFusion, SelfHitBoxesRemovePointsAtTheirHeight) {
  FusionSettings settings = wideSettings();
  // A strut box around the front-right corner at the scan height, and a box over the left side
  // above the scan plane (0.5 .. 1.0 m): only the first removes points at z = 0.30.
  settings.self_hit_boxes.push_back({{0.30, -0.40, 0.0}, {0.45, -0.30, 1.0}});
  settings.self_hit_boxes.push_back({{-0.4, 0.2, 0.5}, {0.4, 0.4, 1.0}});
  ScanFusion fusion{settings};
  addPoint(fusion, 0.40, -0.35);  // in the strut box
  addPoint(fusion, 0.40, -0.30);  // on its edge (y exact): bounds included
  addPoint(fusion, 0.40, -0.25);  // beside it
  addPoint(fusion, 0.00, 0.30);   // under the high box
  ASSERT_EQ(fusion.fused().size(), 2u);
  expectPoint(fusion.fused()[0], 0.40, -0.25);
  expectPoint(fusion.fused()[1], 0.00, 0.30);
  EXPECT_EQ(fusion.counters().self_hits, 2u);
  EXPECT_EQ(fusion.counters().points_in, 2u);
}

TEST(ScanFusion, TwoScansMerge) {
  ScanFusion fusion{FusionSettings()};
  // Front-right beam 90 deg r = 2 -> (2.45, -0.40), clearance 2.0. Rear-left (yaw +90 deg) beam
  // 90 deg r = 1: sensor +y looks along base -x -> (-1.45, 0.40), clearance 1.0.
  LaserScan front = makeScan(kPi / 2, 0.1, {2.0f});
  front.stamp_s = 10.025;
  LaserScan rear = makeScan(kPi / 2, 0.1, {1.0f});
  rear.stamp_s = 10.0;
  ASSERT_EQ(fusion.addScan(front, kFrontRight), ScanError::kOk);
  ASSERT_EQ(fusion.addScan(rear, kRearLeft), ScanError::kOk);
  const PointList& obstacles = fusion.obstacles();
  ASSERT_EQ(obstacles.size(), 2u);
  expectPoint(obstacles[0], -1.45, 0.40);
  expectPoint(obstacles[1], 2.45, -0.40);
  EXPECT_EQ(fusion.fused().size(), 2u);
  EXPECT_EQ(fusion.scansSinceClear(), 2);
  EXPECT_EQ(fusion.oldestStamp(), 10.0);
}

TEST(ScanFusion, OldestStampIsTheEarliestSinceClearWhateverTheOrder) {
  ScanFusion fusion{FusionSettings()};
  for (const double stamp : {10.02, 10.0, 10.03}) {
    LaserScan scan = makeScan(0.0, 0.1, {1.0f});
    scan.stamp_s = stamp;
    ASSERT_EQ(fusion.addScan(scan, kOrigin), ScanError::kOk);
  }
  EXPECT_EQ(fusion.oldestStamp(), 10.0);
  LaserScan rejected = makeScan(0.0, 0.1, {});
  rejected.stamp_s = 1.0;
  ASSERT_EQ(fusion.addScan(rejected, kOrigin), ScanError::kEmptyRanges);
  EXPECT_EQ(fusion.oldestStamp(), 10.0);  // a rejected scan does not age the set
}

TEST(ScanFusion, ObstaclesFollowNewScansAndClearResetsThePeriod) {
  ScanFusion fusion{FusionSettings()};
  EXPECT_TRUE(fusion.obstacles().empty());
  EXPECT_TRUE(std::isnan(fusion.oldestStamp()));
  ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.1, {1.0f}), kOrigin), ScanError::kOk);
  ASSERT_EQ(fusion.obstacles().size(), 1u);
  expectPoint(fusion.obstacles()[0], 1.0, 0.0);
  // A nearer point added after a call must show in the next call.
  ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.1, {0.6f}), kOrigin), ScanError::kOk);
  ASSERT_EQ(fusion.obstacles().size(), 2u);
  expectPoint(fusion.obstacles()[0], 0.6, 0.0, 1e-7);

  fusion.clear();
  EXPECT_TRUE(fusion.fused().empty());
  EXPECT_TRUE(fusion.obstacles().empty());
  EXPECT_EQ(fusion.scansSinceClear(), 0);
  EXPECT_TRUE(std::isnan(fusion.oldestStamp()));
  EXPECT_EQ(fusion.counters().scans_accepted, 2u);  // counters are cumulative

  ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.1, {2.0f}), kOrigin), ScanError::kOk);
  ASSERT_EQ(fusion.obstacles().size(), 1u);
  expectPoint(fusion.obstacles()[0], 2.0, 0.0);
  fusion.resetCounters();
  EXPECT_EQ(fusion.counters().scans_accepted, 0u);
  EXPECT_EQ(fusion.counters().points_in, 0u);
}

namespace {

TEST(ScanFusion, TooCloseBeamsKeepTheirFanOfDirections) {
  // The rear-left LiDAR (on the footprint corner) with a wall 6 mm away: every beam within
  // range_min reads -Inf. All their points lie 1 mm from the sensor; thinned by distance only
  // one would survive and say nothing about where the wall is. By beam angle (15 deg) the fan
  // survives: kept points are at least 15 deg apart, and every beam has a kept point within
  // 15 deg of it (else it would have been kept), so 7 to 13 points cover the 180 deg.
  FusionSettings settings;
  settings.max_points = 40;
  ScanFusion fusion{settings};
  std::vector<float> ranges(181, -kInff);
  ASSERT_EQ(fusion.addScan(makeScan(-kPi / 2, kPi / 180, ranges, 0.06, 5.0), kRearLeft),
            ScanError::kOk);
  const PointList& points = fusion.obstacles();
  ASSERT_GE(points.size(), 7u);
  ASSERT_LE(points.size(), 13u);
  const Point2 sensor(kRearLeft.x, kRearLeft.y);
  for (int beam = 0; beam < 181; ++beam) {
    const double angle = kRearLeft.yaw - kPi / 2 + beam * kPi / 180;
    const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
    double best = -1.0;
    for (const Point2& p : points) best = std::max(best, (p - sensor).normalized().dot(direction));
    EXPECT_GE(best, std::cos(settings.too_close_angular_spacing) - 1e-9) << "beam " << beam;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR((points[i] - sensor).norm(), 0.001, 1e-9);
    for (std::size_t j = 0; j < i; ++j) {
      const double cosine = (points[i] - sensor).normalized().dot((points[j] - sensor).normalized());
      EXPECT_LE(cosine, std::cos(settings.too_close_angular_spacing) + 1e-12) << i << " " << j;
    }
  }
  // Ordinary returns next to them still thin by distance: two returns 2 mm apart are one.
  fusion.clear();
  ASSERT_EQ(fusion.addScan(makeScan(0.0, 0.002 / 0.5, {0.5f, 0.5f}), kOrigin), ScanError::kOk);
  EXPECT_EQ(fusion.obstacles().size(), 1u);
}

TEST(ScanFusion, TooCloseAngularSpacingIsValidated) {
  for (double bad : {0.0, -0.1, 4.0, std::nan("")}) {
    FusionSettings settings;
    settings.too_close_angular_spacing = bad;
    const auto violations = settings.validate();
    ASSERT_EQ(violations.size(), 1u) << bad;
    EXPECT_EQ(violations[0].key, "too_close_angular_spacing");
  }
}

}  // namespace
