#include "iwander_cbmpc/core/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace iwander_cbmpc {
namespace {

void checkSamples(const std::vector<MetricSample>& samples) {
  if (samples.size() < 2) {
    throw std::invalid_argument("computeTrialMetrics: need at least 2 samples, got " +
                                std::to_string(samples.size()));
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const MetricSample& s = samples[i];
    if (!std::isfinite(s.time_s) || !s.wrench.allFinite() || !s.velocity.allFinite()) {
      throw std::invalid_argument("computeTrialMetrics: non-finite value in sample " +
                                  std::to_string(i));
    }
    // Written as "holds" so that equal times (a zero-length interval) are rejected too.
    if (i > 0 && !(s.time_s > samples[i - 1].time_s)) {
      throw std::invalid_argument("computeTrialMetrics: time is not increasing at sample " +
                                  std::to_string(i));
    }
  }
}

// int f(t) dt by the trapezoidal rule over the sample times; f is evaluated per sample, so
// clipping (P^+, P^-) and norms happen before the interpolation, as the metrics define them.
template <typename Integrand>
double trapezoid(const std::vector<MetricSample>& samples, Integrand f) {
  double sum = 0.0;
  double previous = f(samples.front());
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double current = f(samples[i]);
    sum += 0.5 * (previous + current) * (samples[i].time_s - samples[i - 1].time_s);
    previous = current;
  }
  return sum;
}

double planarForce(const MetricSample& s) { return s.wrench.head<2>().norm(); }
double planarSpeed(const MetricSample& s) { return s.velocity.head<2>().norm(); }
double power(const MetricSample& s) { return s.wrench.head<2>().dot(s.velocity.head<2>()); }

// Second derivative of the planar velocity at interior sample l by the three-point formula
// for uneven spacing; it reduces to (v+ - 2 v + v-) / dt^2 for even spacing and is exact for
// a velocity that is quadratic in time.
Eigen::Vector2d jerkAt(const std::vector<MetricSample>& samples, std::size_t l) {
  const double h_before = samples[l].time_s - samples[l - 1].time_s;
  const double h_after = samples[l + 1].time_s - samples[l].time_s;
  const Eigen::Vector2d slope_before =
      (samples[l].velocity.head<2>() - samples[l - 1].velocity.head<2>()) / h_before;
  const Eigen::Vector2d slope_after =
      (samples[l + 1].velocity.head<2>() - samples[l].velocity.head<2>()) / h_after;
  return 2.0 * (slope_after - slope_before) / (h_before + h_after);
}

}  // namespace

TrialMetrics computeTrialMetrics(const std::vector<MetricSample>& samples) {
  checkSamples(samples);
  TrialMetrics m;
  m.duration = samples.back().time_s - samples.front().time_s;
  m.path_length = trapezoid(samples, planarSpeed);
  m.rotation = trapezoid(samples, [](const MetricSample& s) { return std::abs(s.velocity.z()); });

  // Per-unit-path and per-unit-turn figures are undefined without motion; 0 is reported.
  if (m.path_length > 0.0) {
    const double force_path =
        trapezoid(samples, [](const MetricSample& s) { return planarForce(s) * planarSpeed(s); });
    const double positive =
        trapezoid(samples, [](const MetricSample& s) { return std::max(power(s), 0.0); });
    const double negative =
        trapezoid(samples, [](const MetricSample& s) { return std::min(power(s), 0.0); });
    m.linear_energy = force_path / m.path_length;
    m.positive_work = positive / m.path_length;
    m.negative_work = negative / m.path_length;
  }
  if (m.rotation > 0.0) {
    const double torque_turn = trapezoid(samples, [](const MetricSample& s) {
      return std::abs(s.wrench.z()) * std::abs(s.velocity.z());
    });
    m.angular_energy = torque_turn / m.rotation;
  }

  const std::size_t jerk_count = samples.size() - 2;
  if (jerk_count > 0) {
    double sum = 0.0;
    for (std::size_t l = 1; l + 1 < samples.size(); ++l) sum += jerkAt(samples, l).norm();
    m.mean_jerk = sum / static_cast<double>(jerk_count);
  }
  return m;
}

}  // namespace iwander_cbmpc
