// The package's percentile (core/percentile.h) against hand-worked ranks: the sorted sample at
// index ceil((n - 1) q), numpy's method="higher" as the solver benchmark's scorer uses it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "iwander_cbmpc/core/percentile.h"

using iwander_cbmpc::percentile;

namespace {

// 1, 2, ..., n in a scrambled order (the function must sort, not trust the order).
std::vector<double> scrambledOneTo(int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(static_cast<double>((i * 37) % n + 1));
  return v;
}

}  // namespace

TEST(Percentile, EmptyAndNanQuantileAreNan) {
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
  EXPECT_TRUE(std::isnan(percentile({1.0, 2.0}, std::numeric_limits<double>::quiet_NaN())));
}

TEST(Percentile, EndsAreMinimumAndMaximum) {
  const std::vector<double> v{4.0, -1.0, 9.0, 2.5};
  EXPECT_EQ(percentile(v, 0.0), -1.0);
  EXPECT_EQ(percentile(v, 1.0), 9.0);
  EXPECT_EQ(percentile(v, -3.0), -1.0);  // clamped
  EXPECT_EQ(percentile(v, 7.0), 9.0);
  EXPECT_EQ(percentile({5.0}, 0.99), 5.0);
}

TEST(Percentile, HigherRankOfTheBenchmarkScorer) {
  // n = 200: (n - 1) q = 197.01 for p99, rounded up to index 198, the value 199.
  EXPECT_EQ(percentile(scrambledOneTo(200), 0.99), 199.0);
  // n = 200, p50: 99.5 -> index 100 -> 101 (the higher of the two middle values).
  EXPECT_EQ(percentile(scrambledOneTo(200), 0.50), 101.0);
  // n = 101, p50: 50 exactly -> 51, the middle value.
  EXPECT_EQ(percentile(scrambledOneTo(101), 0.50), 51.0);
  // n = 101, p29: 0.29 * 100 is 28.999999999999996 in binary; the rank is 29 -> 30, not 31.
  EXPECT_EQ(percentile(scrambledOneTo(101), 0.29), 30.0);
  // n = 4, p95: 2.85 -> index 3.
  EXPECT_EQ(percentile({10.0, 40.0, 20.0, 30.0}, 0.95), 40.0);
}

TEST(Percentile, ReturnsAMeasuredValueNeverAnInterpolation) {
  const std::vector<double> v{1.0, 3.0};
  EXPECT_EQ(percentile(v, 0.25), 3.0);  // 0.25 -> index 1; interpolation would say 1.5
}
