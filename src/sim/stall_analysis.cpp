#include "iwander_cbmpc/sim/stall_analysis.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "iwander_cbmpc/core/admittance_reference.h"

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kFinalWindowS = 5.0;

void requirePositive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("stall criteria: ") + name +
                                " must be finite and > 0");
  }
}

// The pose `local` of the start frame of `origin`, in the world frame.
WorldPose compose(const WorldPose& origin, const State& local) {
  const double c = std::cos(origin.z());
  const double s = std::sin(origin.z());
  return WorldPose(origin.x() + c * local.x() - s * local.y(),
                   origin.y() + s * local.x() + c * local.y(), origin.z() + local.z());
}

}  // namespace

StallReport analyseStalls(const World& world, const CbmpcSettings& controller,
                          const std::vector<TrialSample>& samples,
                          const StallCriteria& criteria) {
  requirePositive(criteria.rest_speed, "rest_speed");
  requirePositive(criteria.rest_yaw_rate, "rest_yaw_rate");
  requirePositive(criteria.push_force, "push_force");
  requirePositive(criteria.push_torque, "push_torque");
  requirePositive(criteria.bound_tolerance, "bound_tolerance");
  requirePositive(criteria.freeze_duration_s, "freeze_duration_s");
  requirePositive(criteria.free_space_clearance, "free_space_clearance");
  if (!(criteria.freeze_window_s >= criteria.freeze_duration_s) ||
      !std::isfinite(criteria.freeze_window_s)) {
    throw std::invalid_argument(
        "stall criteria: freeze_window_s must be finite and >= freeze_duration_s");
  }

  StallReport report;
  if (samples.size() < 2) return report;
  const double end_s = samples.back().time_s;
  StateTrajectory reference;
  int final_samples = 0, final_pushed = 0;
  // The free-stall samples of the trailing window.
  struct FreeSample {
    double time_s, interval_s, clearance;
  };
  std::deque<FreeSample> window;
  double window_free_s = 0.0;
  bool in_freeze = false;
  double freeze_start_s = 0.0, freeze_min_clearance = 0.0;
  const auto endFreeze = [&](double end_time_s) {
    if (!in_freeze) return;
    in_freeze = false;
    ++report.freezes;
    if (freeze_min_clearance >= criteria.free_space_clearance) ++report.free_space_freezes;
    if (end_time_s - freeze_start_s > report.longest_freeze_s) {
      report.longest_freeze_s = end_time_s - freeze_start_s;
      report.longest_freeze_at_s = freeze_start_s;
      report.longest_freeze_clearance = freeze_min_clearance;
    }
  };
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const TrialSample& s = samples[i];
    // Each sample stands for the interval since the previous one.
    const double dt = std::max(0.0, s.time_s - samples[i - 1].time_s);
    const bool pushing = s.wrench.head<2>().norm() >= criteria.push_force ||
                         std::abs(s.wrench.z()) >= criteria.push_torque;
    const bool in_final_window = s.time_s >= end_s - kFinalWindowS;
    if (in_final_window) {
      ++final_samples;
      final_pushed += pushing ? 1 : 0;
    }
    const bool at_rest = s.velocity.head<2>().norm() < criteria.rest_speed &&
                         std::abs(s.velocity.z()) < criteria.rest_yaw_rate;
    bool free_stall = false;
    if (pushing && at_rest) {
      report.stalled_s += dt;
      admittanceReference(controller.admittance, s.wrench, s.velocity, controller.ocp.step_s,
                          controller.ocp.horizon_steps, reference);
      // Held: the reference breaks the bound the CBFs put on the clearance c(t),
      //   c(t) >= floor + (c_0 - floor) exp(-gamma t),  floor = min(c_0, safety_margin),
      // by more than the tolerance at one of its poses. A reference that slides along a wall
      // or turns away from it keeps that bound, and a walker at rest under it is frozen.
      const double floor = std::min(s.clearance, controller.ocp.safety_margin);
      bool held = false;
      for (std::size_t k = 1; k < reference.size() && !held; ++k) {
        const double t = static_cast<double>(k) * controller.ocp.step_s;
        const double bound =
            floor + (s.clearance - floor) * std::exp(-controller.ocp.cbf_rate * t);
        held = world.clearance(compose(s.pose, reference[k]), controller.footprint) <
               bound - criteria.bound_tolerance;
      }
      if (in_final_window) report.final_held = held;
      (held ? report.held_s : report.free_s) += dt;
      free_stall = !held;
    }
    // The trailing window: a freeze starts when it holds freeze_duration_s of free stall (the
    // tolerance keeps exactly 40 samples of 25 ms a freeze) and ends when it holds none.
    if (free_stall) {
      window.push_back({s.time_s, dt, s.clearance});
      window_free_s += dt;
    }
    while (!window.empty() && window.front().time_s <= s.time_s - criteria.freeze_window_s) {
      window_free_s -= window.front().interval_s;
      window.pop_front();
    }
    if (!in_freeze && window_free_s >= criteria.freeze_duration_s - 1e-9) {
      // The freeze began with the window's first free sample, and its clearance counts from
      // there: every free-stall sample of a freeze in free space is 0.3 m from everything.
      in_freeze = true;
      freeze_start_s = window.front().time_s - window.front().interval_s;
      freeze_min_clearance = std::numeric_limits<double>::infinity();
      for (const FreeSample& f : window) {
        freeze_min_clearance = std::min(freeze_min_clearance, f.clearance);
      }
    }
    if (in_freeze) {
      if (free_stall) freeze_min_clearance = std::min(freeze_min_clearance, s.clearance);
      if (window.empty()) endFreeze(s.time_s - criteria.freeze_window_s);
    }
  }
  endFreeze(end_s);
  report.final_push_fraction =
      final_samples > 0 ? static_cast<double>(final_pushed) / final_samples : 0.0;
  return report;
}

}  // namespace sim
}  // namespace iwander_cbmpc
