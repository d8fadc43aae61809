// Hand-computed checks of the trial metrics on short synthetic series.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "iwander_cbmpc/core/metrics.h"

namespace iwander_cbmpc {
namespace {

constexpr double kTol = 1e-12;

MetricSample sample(double t, const Wrench& f, const Input& v) {
  MetricSample s;
  s.time_s = t;
  s.wrench = f;
  s.velocity = v;
  return s;
}

// Samples at the given times with the same wrench and velocity.
std::vector<MetricSample> constantSeries(const std::vector<double>& times, const Wrench& f,
                                         const Input& v) {
  std::vector<MetricSample> out;
  for (double t : times) out.push_back(sample(t, f, v));
  return out;
}

TEST(Metrics, ConstantPushAlongConstantVelocity) {
  // 10 N along x at 0.5 m/s for 2 s: s = 1 m, int |F| ds = 10 J, int P dt = 10 J.
  const auto m = computeTrialMetrics(constantSeries({0.0, 0.5, 1.0, 1.5, 2.0},
                                                    Wrench(10.0, 0.0, 0.0),
                                                    Input(0.5, 0.0, 0.0)));
  EXPECT_NEAR(m.path_length, 1.0, kTol);
  EXPECT_NEAR(m.duration, 2.0, kTol);
  EXPECT_NEAR(m.linear_energy, 10.0, kTol);
  EXPECT_NEAR(m.positive_work, 10.0, kTol);
  EXPECT_NEAR(m.negative_work, 0.0, kTol);
  EXPECT_NEAR(m.rotation, 0.0, kTol);
  EXPECT_NEAR(m.angular_energy, 0.0, kTol);
  EXPECT_NEAR(m.mean_jerk, 0.0, kTol);
}

TEST(Metrics, ObliqueForceCountsFullNormForEnergyButOnlyProjectionForWork) {
  // |F| = |(6, 8)| = 10 N, but P = 6 * 0.5 = 3 W: E_L = 10 N, W+ = 3 * 2 / 1 = 6 N.
  const auto m = computeTrialMetrics(
      constantSeries({0.0, 1.0, 2.0}, Wrench(6.0, 8.0, 0.0), Input(0.5, 0.0, 0.0)));
  EXPECT_NEAR(m.path_length, 1.0, kTol);
  EXPECT_NEAR(m.linear_energy, 10.0, kTol);
  EXPECT_NEAR(m.positive_work, 6.0, kTol);
  EXPECT_NEAR(m.negative_work, 0.0, kTol);
}

TEST(Metrics, PushingAgainstTheMotionGivesNegativeWork) {
  // -4 N against 0.5 m/s: P = -2 W for 2 s over 1 m.
  const auto m = computeTrialMetrics(
      constantSeries({0.0, 1.0, 2.0}, Wrench(-4.0, 0.0, 0.0), Input(0.5, 0.0, 0.0)));
  EXPECT_NEAR(m.linear_energy, 4.0, kTol);
  EXPECT_NEAR(m.positive_work, 0.0, kTol);
  EXPECT_NEAR(m.negative_work, -4.0, kTol);
}

TEST(Metrics, PowerIsClippedPerSampleBeforeIntegration) {
  // P = 10, 0, -10 W at t = 0, 1, 2 with 1 m/s along x (s = 2 m).
  // int P^+ dt = (10 + 0) / 2 = 5 J and int P^- dt = (0 - 10) / 2 = -5 J, so W+- = +-2.5 N;
  // integrating P first and clipping after would give 0 for both.
  // int |F| |v| dt = (10 + 0) / 2 + (0 + 10) / 2 = 10 J, E_L = 5 N.
  const Input v(1.0, 0.0, 0.0);
  const std::vector<MetricSample> series{sample(0.0, Wrench(10.0, 0.0, 0.0), v),
                                         sample(1.0, Wrench::Zero(), v),
                                         sample(2.0, Wrench(-10.0, 0.0, 0.0), v)};
  const auto m = computeTrialMetrics(series);
  EXPECT_NEAR(m.path_length, 2.0, kTol);
  EXPECT_NEAR(m.positive_work, 2.5, kTol);
  EXPECT_NEAR(m.negative_work, -2.5, kTol);
  EXPECT_NEAR(m.linear_energy, 5.0, kTol);
}

TEST(Metrics, VaryingForceAndSpeedUseTrapezoidOfTheProduct) {
  // |F| = 1, 2, 3 N and |v| = 0, 1, 2 m/s (along y) at t = 0, 1, 2.
  // int |F| |v| dt = (0 + 2) / 2 + (2 + 6) / 2 = 5 J, s = (0 + 1) / 2 + (1 + 2) / 2 = 2 m.
  const std::vector<MetricSample> series{
      sample(0.0, Wrench(0.0, 1.0, 0.0), Input(0.0, 0.0, 0.0)),
      sample(1.0, Wrench(0.0, 2.0, 0.0), Input(0.0, 1.0, 0.0)),
      sample(2.0, Wrench(0.0, 3.0, 0.0), Input(0.0, 2.0, 0.0))};
  const auto m = computeTrialMetrics(series);
  EXPECT_NEAR(m.path_length, 2.0, kTol);
  EXPECT_NEAR(m.linear_energy, 2.5, kTol);
  EXPECT_NEAR(m.positive_work, 2.5, kTol);  // force along the velocity: P = |F| |v|
}

TEST(Metrics, PureRotationWithConstantTorque) {
  // 3 N m at -0.5 rad/s for 4 s: theta = 2 rad (unsigned), E_A = 3 * 0.5 * 4 / 2 = 3 N m.
  // No path, so E_L and the works are 0 even though a planar force is applied.
  const auto m = computeTrialMetrics(constantSeries({0.0, 1.0, 2.0, 3.0, 4.0},
                                                    Wrench(5.0, 0.0, -3.0),
                                                    Input(0.0, 0.0, -0.5)));
  EXPECT_NEAR(m.rotation, 2.0, kTol);
  EXPECT_NEAR(m.angular_energy, 3.0, kTol);
  EXPECT_NEAR(m.path_length, 0.0, kTol);
  EXPECT_NEAR(m.linear_energy, 0.0, kTol);
  EXPECT_NEAR(m.positive_work, 0.0, kTol);
  EXPECT_NEAR(m.negative_work, 0.0, kTol);
  EXPECT_NEAR(m.duration, 4.0, kTol);
}

TEST(Metrics, QuadraticVelocityHasConstantJerkOnUnevenSamples) {
  // v = (3, 4) t^2 / 2 has d2v/dt2 = (3, 4), |J| = 5 m/s^3. Three-point second differences
  // are exact for a quadratic on any spacing. omega is cubic on purpose: it must not count.
  const std::vector<double> times{0.0, 0.1, 0.25, 0.3, 0.5, 0.8, 1.0};
  std::vector<MetricSample> series;
  for (double t : times) {
    series.push_back(sample(t, Wrench::Zero(), Input(1.5 * t * t, 2.0 * t * t, 7.0 * t * t * t)));
  }
  EXPECT_NEAR(computeTrialMetrics(series).mean_jerk, 5.0, 1e-6);
}

TEST(Metrics, MeanJerkAveragesOverSamplesMinusTwo) {
  // vx = 0, 0, 1, 0 at dt = 0.5 s: second differences 1 and -2 m/s, / 0.25 s^2 gives
  // |J| = 4 and 8 m/s^3; the mean over L = 2 values is 6 m/s^3.
  const std::vector<MetricSample> series{
      sample(0.0, Wrench::Zero(), Input(0.0, 0.0, 0.0)),
      sample(0.5, Wrench::Zero(), Input(0.0, 0.0, 0.0)),
      sample(1.0, Wrench::Zero(), Input(1.0, 0.0, 0.0)),
      sample(1.5, Wrench::Zero(), Input(0.0, 0.0, 0.0))};
  EXPECT_NEAR(computeTrialMetrics(series).mean_jerk, 6.0, 1e-9);
}

TEST(Metrics, TwoSamplesHaveNoJerkValues) {
  const auto m = computeTrialMetrics(
      constantSeries({0.0, 1.0}, Wrench(2.0, 0.0, 0.0), Input(1.0, 0.0, 0.0)));
  EXPECT_NEAR(m.mean_jerk, 0.0, kTol);
  EXPECT_NEAR(m.linear_energy, 2.0, kTol);
}

TEST(Metrics, InvalidSeriesThrow) {
  const Wrench f(1.0, 0.0, 0.0);
  const Input v(1.0, 0.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(computeTrialMetrics({}), std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics({sample(0.0, f, v)}), std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics(constantSeries({0.0, 1.0, 1.0}, f, v)), std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics(constantSeries({0.0, 2.0, 1.0}, f, v)), std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics(constantSeries({0.0, nan, 2.0}, f, v)), std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics({sample(0.0, f, v), sample(1.0, Wrench(0.0, nan, 0.0), v)}),
               std::invalid_argument);
  EXPECT_THROW(computeTrialMetrics({sample(0.0, f, Input(0.0, 0.0, inf)), sample(1.0, f, v)}),
               std::invalid_argument);
}

}  // namespace
}  // namespace iwander_cbmpc
