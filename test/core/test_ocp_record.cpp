// OCP records (core/ocp_record.h): what is written is read back bit for bit, and a malformed
// record is refused with a reason rather than guessed at.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "iwander_cbmpc/core/ocp_record.h"

namespace iwander_cbmpc {
namespace {

constexpr int kN = 4;

OcpRecord sampleRecord() {
  OcpRecord r;
  OcpData& d = r.data;
  for (int k = 0; k <= kN; ++k) d.reference.emplace_back(0.1 * k + 1e-17, -0.03 * k, 1.0 / 3.0 * k);
  d.previous_input = Input(0.2, -0.1, 0.05);
  d.previous_input2 = Input(0.19, -0.09, 1e-300);
  d.row_face = RowFace::kLargestRow;
  d.effort_term = InputPenalty::kReferenceDeviation;
  d.jerk_term = InputPenalty::kAbsolute;
  d.yaw_band = 2e-4;
  d.yaw_rate_reference = {0.01, 0.02, 0.03, 0.04};
  for (int k = 0; k < kN; ++k) d.reference_inputs.emplace_back(0.3, 0.01 * k, -0.02);
  d.obstacles.emplace_back(0.45 + 1e-12, 0.4);
  d.obstacles.emplace_back(-1.0 / 7.0, 2.5);
  d.obstacles.emplace_back(0.6, -0.5);
  d.barrier_floor = {1e-12, 0.01, 0.01};
  d.point_kinds = {PointKind::kNearEnd, PointKind::kSample, PointKind::kSideSurface};
  for (int k = 0; k < kN; ++k) r.warm.emplace_back(0.25, -0.01, std::sqrt(2.0) * k);
  return r;
}

std::string written(const OcpRecord& r) {
  std::ostringstream out;
  writeOcpRecord(out, r.data, r.warm);
  return out.str();
}

bool read(const std::string& text, OcpRecord& r, std::string& error) {
  std::istringstream in(text);
  return readOcpRecord(in, r, error);
}

TEST(OcpRecord, RoundTripIsExact) {
  const OcpRecord a = sampleRecord();
  OcpRecord b;
  std::string error;
  ASSERT_TRUE(read(written(a), b, error)) << error;
  EXPECT_EQ(b.data.reference, a.data.reference);
  EXPECT_EQ(b.data.previous_input, a.data.previous_input);
  EXPECT_EQ(b.data.previous_input2, a.data.previous_input2);
  EXPECT_EQ(b.data.row_face, a.data.row_face);
  EXPECT_EQ(b.data.effort_term, a.data.effort_term);
  EXPECT_EQ(b.data.jerk_term, a.data.jerk_term);
  EXPECT_EQ(b.data.yaw_band, a.data.yaw_band);
  EXPECT_EQ(b.data.yaw_rate_reference, a.data.yaw_rate_reference);
  EXPECT_EQ(b.data.reference_inputs, a.data.reference_inputs);
  ASSERT_EQ(b.data.obstacles.size(), a.data.obstacles.size());
  for (std::size_t i = 0; i < a.data.obstacles.size(); ++i) {
    EXPECT_EQ(b.data.obstacles[i], a.data.obstacles[i]);
  }
  EXPECT_EQ(b.data.barrier_floor, a.data.barrier_floor);
  EXPECT_EQ(b.data.point_kinds, a.data.point_kinds);
  EXPECT_EQ(b.warm, a.warm);
  EXPECT_EQ(written(b), written(a));
}

TEST(OcpRecord, AnEmptyFloorListReadsBackAsZeroFloors) {
  OcpRecord a = sampleRecord();
  a.data.barrier_floor.clear();
  OcpRecord b;
  std::string error;
  ASSERT_TRUE(read(written(a), b, error)) << error;
  EXPECT_EQ(b.data.barrier_floor, std::vector<double>(3, 0.0));
}

// `text` with the token after the line that starts with `key` replaced by `token`.
std::string withToken(std::string text, const std::string& key, const std::string& token) {
  const std::size_t line = text.find("\n" + key + " ");
  EXPECT_NE(line, std::string::npos) << key;
  const std::size_t start = line + 1 + key.size() + 1;
  const std::size_t end = text.find_first_of(" \n", start);
  return text.replace(start, end - start, token);
}

// The sample record with its side-surface point dropped: what versions 1 and 2 can hold.
OcpRecord twoPointRecord() {
  OcpRecord r = sampleRecord();
  r.data.obstacles.pop_back();
  r.data.barrier_floor.pop_back();
  r.data.point_kinds.pop_back();
  return r;
}

TEST(OcpRecord, AVersion2RecordReadsItsTooCloseFlagsAsKinds) {
  std::string text = written(twoPointRecord());
  text.replace(0, std::string("cbmpc-ocp-record 3").size(), "cbmpc-ocp-record 2");
  OcpRecord r;
  std::string error;
  ASSERT_TRUE(read(text, r, error)) << error;
  EXPECT_EQ(r.data.point_kinds, twoPointRecord().data.point_kinds);
  // Version 2 knew no side surfaces: a 2 there is refused.
  const std::size_t at = text.find(" 9.9999999999999998e-13 1\n");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_FALSE(read(text.replace(at, std::string(" 9.9999999999999998e-13 1").size(),
                                 " 9.9999999999999998e-13 2"),
                    r, error));
}

TEST(OcpRecord, AVersion1RecordReadsWithoutTooCloseFlags) {
  // Version 1 wrote "x y floor" per obstacle and no flag: every point reads as measured.
  std::string text = written(twoPointRecord());
  text.replace(0, std::string("cbmpc-ocp-record 3").size(), "cbmpc-ocp-record 1");
  const std::size_t obstacles = text.find("\nobstacles 2\n");
  ASSERT_NE(obstacles, std::string::npos);
  std::size_t line = obstacles + std::string("\nobstacles 2\n").size();
  for (int i = 0; i < 2; ++i) {
    const std::size_t end = text.find('\n', line);
    const std::size_t space = text.rfind(' ', end);
    text.erase(space, end - space);  // drop the flag
    line = text.find('\n', line) + 1;
  }
  OcpRecord r;
  std::string error;
  ASSERT_TRUE(read(text, r, error)) << error;
  EXPECT_TRUE(r.data.point_kinds.empty());
  EXPECT_EQ(r.data.barrier_floor, twoPointRecord().data.barrier_floor);
  EXPECT_EQ(r.data.kindOf(0), PointKind::kSample);
}

TEST(OcpRecord, MalformedRecordsAreRefusedWithAReason) {
  const std::string good = written(sampleRecord());
  const auto refused = [](const std::string& text) {
    OcpRecord r;
    std::string error;
    const bool ok = read(text, r, error);
    return !ok && !error.empty();
  };
  OcpRecord r;
  std::string error;
  ASSERT_TRUE(read(good, r, error)) << error;
  EXPECT_TRUE(refused(""));
  EXPECT_TRUE(refused(good.substr(0, good.size() / 2)));       // truncated
  EXPECT_TRUE(refused(good.substr(0, good.rfind("end"))));     // no end
  std::string v = good;
  v.replace(0, std::string("cbmpc-ocp-record 3").size(), "cbmpc-ocp-record 4");
  EXPECT_TRUE(refused(v));                                      // unknown version
  // The kind of the first obstacle (after its floor 1e-12) must be 0, 1 or 2.
  std::string flag = good;
  const std::size_t at = flag.find(" 9.9999999999999998e-13 1\n");
  ASSERT_NE(at, std::string::npos) << good;
  EXPECT_TRUE(refused(flag.replace(at, std::string(" 9.9999999999999998e-13 1").size(),
                                   " 9.9999999999999998e-13 3")));
  flag = good;
  EXPECT_TRUE(refused(flag.replace(at, std::string(" 9.9999999999999998e-13 1").size(),
                                   " 9.9999999999999998e-13 0.5")));
  EXPECT_TRUE(refused(withToken(good, "previous_input", "nan")));
  EXPECT_TRUE(refused(withToken(good, "previous_input", "inf")));
  EXPECT_TRUE(refused(withToken(good, "previous_input", "0.2x")));   // trailing junk
  EXPECT_TRUE(refused(withToken(good, "row_face", "largest_rwo")));  // unknown rule
  EXPECT_TRUE(refused(withToken(good, "effort_term", "relative")));
  EXPECT_TRUE(refused(withToken(good, "obstacles", "9")));           // more than written
  EXPECT_TRUE(refused(withToken(good, "obstacles", "-1")));
  EXPECT_TRUE(refused(withToken(good, "obstacles", "1.5")));
  EXPECT_TRUE(refused(withToken(good, "horizon", "0")));
  EXPECT_TRUE(refused(withToken(good, "reference_inputs", "3")));    // neither 0 nor N
}

}  // namespace
}  // namespace iwander_cbmpc
