// cbmpc_bench_transparency: how the walker feels in free space against its admittance model.
//
// In an empty world (both LiDARs ray-cast, nothing within range), the supervisor and controller
// the walker runs, the simulator's base (its acceleration limits), 40 Hz, a wrench applied along
// one axis at a time (x, y, yaw) with one of three profiles:
//   step      F0 from t = 0 for 20 s
//   ramp      0 to F0 over 10 s, then F0 for 10 s
//   sine      F0 sin(2 pi 0.2 t) for 30 s
// and the admittance model M v' + D v = F integrated alongside (RK4, 40 Hz) from rest.
// Per controller and case it prints:
//   D_eff     F / v over the last 5 s of the step (the effective damping the user feels)
//             [N s/m or N m s/rad], and its ratio to D;
//   ratio     the walker's velocity over the model's: the step's settled values, the ramp's
//             least-squares gain, the sine's amplitude ratio;
//   lag       sine: the shift of the walker's velocity behind the model's that maximises their
//             normalised cross-correlation (0 .. 2 s at 25 ms); step: the walker's 63 % rise
//             time minus the model's (negative: the walker is quicker); ramp: none [ms];
//   jerk      RMS jerk of the base velocity [m/s^3 or rad/s^3];
// and, along x, the force to cruise at 0.8 m/s (0.8 D_eff, then checked by a run at that force).
// F0: 10 N in x and y, 2.5 N m in yaw (the steady model speed F0 / D = 0.5 m/s, 0.125 rad/s:
// within the input limits). Controllers: the CB-MPC with each form of its effort and jerk
// terms (ocp.effort_term / ocp.jerk_term), the AC baseline, and the model itself: each period
// the admittance model's velocity one period on from the measured velocity (RK4, i.e. the exact
// sampled model), commanded to the same base. That row is what "feels exactly like the model"
// means for a 10 Hz command on this base; a controller's jerk above it is jerk it adds.
// The AC steps the model exactly over each period (zero-order hold on F and D): in free space
// its rows equal the model's.
// A benchmark, not a test: it prints and exits 0; timing plays no part (simulated time).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/world.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"
#include "../tools/command_line.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::supervisor;

constexpr const char* kUsage =
    "usage: cbmpc_bench_transparency\n"
    "How the walker feels in free space against its admittance model: for a step, a ramp and a\n"
    "sine of wrench along x, y and yaw, per controller (CB-MPC with each effort term, AC), the\n"
    "effective damping, the command / admittance ratio, the lag (cross-correlation peak), the\n"
    "RMS jerk, and the force to cruise at 0.8 m/s. Simulated time; prints and exits 0.\n";

constexpr double kRate = 40.0;  // base and LiDAR rate [Hz]

enum class Profile { kStep, kRamp, kSine };
const char* name(Profile p) {
  return p == Profile::kStep ? "step" : p == Profile::kRamp ? "ramp" : "sine";
}
double duration(Profile p) { return p == Profile::kSine ? 30.0 : 20.0; }
double force(Profile p, double f0, double t) {
  switch (p) {
    case Profile::kStep: return f0;
    case Profile::kRamp: return f0 * std::min(t / 10.0, 1.0);
    case Profile::kSine: return f0 * std::sin(2.0 * M_PI * 0.2 * t);
  }
  return 0.0;
}

struct Controller {
  const char* label;
  ControllerKind kind;
  InputPenalty effort;
  InputPenalty jerk;
  bool model_itself = false;  // command the sampled admittance model, no controller
};

struct Run {
  std::vector<double> walker;  // base velocity along the axis, 40 Hz
  std::vector<double> model;   // admittance model velocity, 40 Hz
  std::vector<double> force;
};

Run simulate(const Controller& c, int axis, Profile profile, double f0) {
  SupervisorConfig config;
  config.controller = c.kind;
  config.cbmpc.ocp.effort_term = c.effort;
  config.cbmpc.ocp.jerk_term = c.jerk;
  config.cbmpc.solver.max_solve_time_s = 2.0;  // outcomes, not this machine's timing
  config.admittance.admittance = config.cbmpc.admittance;
  config.timing = TimingMode::kSimulated;
  ControlPeriodSupervisor period(config);
  const sim::World empty;
  sim::LegModel legs;
  legs.enabled = false;
  sim::LidarSim front(sim::frontRightLidar(), 1);
  sim::LidarSim rear(sim::rearLeftLidar(), 2);
  sim::OmniBase base(sim::OmniBaseSettings(), config.cbmpc.footprint, sim::WorldPose::Zero(), 0.0);
  const double mass = config.cbmpc.admittance.mass[axis];
  const double damping = config.cbmpc.admittance.damping[axis];
  const double dt = 1.0 / kRate;
  const int substeps = static_cast<int>(std::lround(config.cbmpc.ocp.step_s * kRate));
  Run run;
  double v_model = 0.0;
  double t = 0.0;
  Input command = Input::Zero();
  for (int k = 0; t < duration(profile) - 1e-9; ++k) {
    if (k % substeps == 0) {
      const perception::LaserScan a = front.scan(empty, base.pose(), legs, t);
      const perception::LaserScan b = rear.scan(empty, base.pose(), legs, t);
      PeriodInput in;
      in.armed = true;
      in.tf_available = true;
      in.lidars[0].scan = &a;
      in.lidars[0].mount = front.settings().mount;
      in.lidars[1].scan = &b;
      in.lidars[1].mount = rear.settings().mount;
      for (LidarInput& l : in.lidars) {
        l.sequence = static_cast<std::uint64_t>(k) + 1;
        l.age_s = 0.0;
      }
      in.wrench = Wrench::Zero();
      in.wrench[axis] = force(profile, f0, t);
      in.wrench_age_s = 0.0;
      in.measured_velocity = base.velocity();
      if (c.model_itself) {
        command = admittanceVelocity(config.cbmpc.admittance, in.wrench, base.velocity(),
                                     config.cbmpc.ocp.step_s, 1);
      } else {
        command = period.runPeriod(in).command;
      }
    }
    base.step(empty, command, dt);
    // The model sees the wrench the walker's user applies, sampled as the controller samples it.
    const double f = force(profile, f0, std::floor(t / config.cbmpc.ocp.step_s + 1e-9) *
                                            config.cbmpc.ocp.step_s);
    const auto accel = [&](double v) { return (f - damping * v) / mass; };
    const double k1 = accel(v_model), k2 = accel(v_model + 0.5 * dt * k1),
                 k3 = accel(v_model + 0.5 * dt * k2), k4 = accel(v_model + dt * k3);
    v_model += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t += dt;
    run.walker.push_back(base.velocity()[axis]);
    run.model.push_back(v_model);
    run.force.push_back(f);
  }
  return run;
}

double mean(const std::vector<double>& v, std::size_t from) {
  double s = 0.0;
  for (std::size_t i = from; i < v.size(); ++i) s += v[i];
  return v.size() > from ? s / static_cast<double>(v.size() - from) : 0.0;
}

// Shift (samples) of `walker` behind `model` with the largest normalised cross-correlation
// (Pearson, means removed over the overlap): the raw product of two rising signals grows with
// the shift and would always pick the largest.
int lagSamples(const Run& r) {
  int best = 0;
  double best_c = -HUGE_VAL;
  for (int s = 0; s <= static_cast<int>(2.0 * kRate); ++s) {
    const std::size_t shift = static_cast<std::size_t>(s);
    const std::size_t n = r.walker.size() - shift;
    double mw = 0.0, mm = 0.0;
    for (std::size_t i = shift; i < r.walker.size(); ++i) {
      mw += r.walker[i];
      mm += r.model[i - shift];
    }
    mw /= static_cast<double>(n);
    mm /= static_cast<double>(n);
    double wm = 0.0, ww = 0.0, m2 = 0.0;
    for (std::size_t i = shift; i < r.walker.size(); ++i) {
      const double a = r.walker[i] - mw;
      const double b = r.model[i - shift] - mm;
      wm += a * b;
      ww += a * a;
      m2 += b * b;
    }
    const double c = ww > 0.0 && m2 > 0.0 ? wm / std::sqrt(ww * m2) : -HUGE_VAL;
    if (c > best_c + 1e-12) {
      best_c = c;
      best = s;
    }
  }
  return best;
}

// Step: the walker's 63 % rise time minus the model's, each to its own final value [samples].
int riseLagSamples(const Run& r) {
  const std::size_t tail = r.walker.size() - static_cast<std::size_t>(5.0 * kRate);
  const auto rise = [&](const std::vector<double>& v) {
    const double target = 0.632 * mean(v, tail);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) >= std::abs(target)) return static_cast<int>(i);
    }
    return static_cast<int>(v.size());
  };
  return rise(r.walker) - rise(r.model);
}

double gain(const Run& r, Profile p) {
  if (p == Profile::kStep) {
    const std::size_t from = r.walker.size() - static_cast<std::size_t>(5.0 * kRate);
    return mean(r.walker, from) / mean(r.model, from);
  }
  // Least squares walker ~ g model (ramp), or the RMS ratio over the last 20 s (sine).
  const std::size_t from = p == Profile::kSine ? static_cast<std::size_t>(10.0 * kRate) : 0;
  double wm = 0.0, mm = 0.0, ww = 0.0;
  for (std::size_t i = from; i < r.walker.size(); ++i) {
    wm += r.walker[i] * r.model[i];
    mm += r.model[i] * r.model[i];
    ww += r.walker[i] * r.walker[i];
  }
  return p == Profile::kSine ? std::sqrt(ww / mm) : wm / mm;
}

double rmsJerk(const Run& r) {
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 2; i < r.walker.size(); ++i) {
    const double j = (r.walker[i] - 2.0 * r.walker[i - 1] + r.walker[i - 2]) * kRate * kRate;
    s += j * j;
    ++n;
  }
  return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc > 1) {
    std::fprintf(stderr, "cbmpc_bench_transparency: unknown argument %s\n%s", argv[1], kUsage);
    return 2;
  }
  const Controller controllers[] = {
      {"CB-MPC deviation (default)", ControllerKind::kCbmpc, InputPenalty::kReferenceDeviation,
       InputPenalty::kReferenceDeviation},
      {"CB-MPC deviation, R only", ControllerKind::kCbmpc, InputPenalty::kReferenceDeviation,
       InputPenalty::kAbsolute},
      {"CB-MPC absolute", ControllerKind::kCbmpc, InputPenalty::kAbsolute,
       InputPenalty::kAbsolute},
      {"AC", ControllerKind::kAdmittance, InputPenalty::kAbsolute, InputPenalty::kAbsolute},
      {"model itself (sampled)", ControllerKind::kAdmittance, InputPenalty::kAbsolute,
       InputPenalty::kAbsolute, true}};
  const char* axes[] = {"x", "y", "yaw"};
  const double f0[] = {10.0, 10.0, 2.5};
  const double d_model = AdmittanceSettings().damping.x();
  std::printf("free space, simulated time, 40 Hz base; admittance M = %.0f, D = %.0f per axis\n",
              AdmittanceSettings().mass.x(), d_model);
  std::printf("%-28s %-4s %-5s %9s %7s %7s %7s %9s\n", "controller", "axis", "case", "D_eff",
              "D_eff/D", "ratio", "lag_ms", "rms_jerk");
  for (const Controller& c : controllers) {
    double d_eff_x = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      for (Profile p : {Profile::kStep, Profile::kRamp, Profile::kSine}) {
        const Run r = simulate(c, axis, p, f0[axis]);
        const double g = gain(r, p);
        double d_eff = NAN;
        if (p == Profile::kStep) {
          const std::size_t from = r.walker.size() - static_cast<std::size_t>(5.0 * kRate);
          d_eff = f0[axis] / mean(r.walker, from);
          if (axis == 0) d_eff_x = d_eff;
        }
        const double damping = AdmittanceSettings().damping[axis];
        // Lag: the sine's phase (cross-correlation peak); the step's 63 % rise-time difference;
        // none for the ramp (two ramps correlate at any shift).
        const double lag_ms = p == Profile::kSine   ? 1e3 * lagSamples(r) / kRate
                              : p == Profile::kStep ? 1e3 * riseLagSamples(r) / kRate
                                                    : NAN;
        std::printf("%-28s %-4s %-5s %9.2f %7.3f %7.3f %7.0f %9.3f\n", c.label, axes[axis],
                    name(p), d_eff, d_eff / damping, g, lag_ms, rmsJerk(r));
      }
    }
    // The force to cruise at 0.8 m/s along x, and the speed a run at that force settles at.
    const double f_cruise = 0.8 * d_eff_x;
    const Run check = simulate(c, 0, Profile::kStep, f_cruise);
    const double v = mean(check.walker, check.walker.size() - static_cast<std::size_t>(5.0 * kRate));
    std::printf("%-27s force to cruise at 0.8 m/s: %.1f N (run at it settles at %.3f m/s)\n",
                c.label, f_cruise, v);
  }
  return 0;
}
