// cbmpc_bench_contact [--seeds N] [--duration S] [--budget S] [--scene NAME] [--dump DIR]
//
// The solver where the walker is pressed against things: closed-loop periods of the full
// simulated loop (both LiDARs ray-cast at 40 Hz, fusion, supervisor, base with contacts) in
// scenes built here, driven by a scripted push instead of the simulated user, so that every
// period of a run is spent leaning on a wall, a corner, a door jamb or a box:
//
//   F = F0 e_goal + 0.6 F0 sin(2 pi t / 5 s) n_goal + noise    (world frame; n_goal: left normal)
//   tau = clamp(6 wrap(psi_goal - theta) + 3 sin(2 pi t / 7 s + phase) + noise, +-8 N m)
//
// e_goal points from the walker to the scene's goal, behind the obstacle, so the push never
// gives up; the sideways term probes along the obstacle and the torque turns the walker against
// it. F0 is 15, 25, 40 N for seeds 1, 2, 3 (then again), the start is shifted by a few cm and
// degrees per seed. The solver's budget (default 2 s) is set so that no time limit interferes:
// what fails here fails in the method. Prints per scene the solve time p50 / p99 / max (the
// solver alone, steady clock, one thread), SLSQP runs per solve, every solve that did not
// converge by its reason, the solves that used slack and the largest slack. --dump writes each
// such solve as an OCP record (core/ocp_record.h) for a test to replay.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/ocp_record.h"
#include "iwander_cbmpc/core/ocp_solver.h"
#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "../tools/command_line.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

constexpr const char* kUsage =
    "usage: cbmpc_bench_contact [--seeds N] [--duration S] [--budget S] [--scene NAME]\n"
    "                           [--dump DIR]\n"
    "Closed-loop periods of the simulated walker pressed against walls, corners, door jambs\n"
    "and boxes by a scripted push (probing sideways, turning). Per scene: solve time p50 / p99\n"
    "/ max, SLSQP runs per solve, solves that did not converge by reason, solves with slack.\n"
    "  --seeds N      runs per scene (default 3)\n"
    "  --duration S   simulated seconds per run (default 30)\n"
    "  --budget S     solver.max_solve_time_s (default 2: no time limit interferes)\n"
    "  --scene NAME   only this scene (wall, corner, dead_end, door, box, gap, clutter)\n"
    "  --dump DIR     write each solve that did not converge or used slack as an OCP record\n";

constexpr double kPi = 3.14159265358979323846;
constexpr double kContactClearance = 0.05;  // a period "in contact" below this clearance [m]

struct Scene {
  std::string name;
  std::string what;
  WorldPose start;
  Point2 goal;
  World world;
};

// The footprint is 0.90 m x 0.80 m (Table II); the scenes are sized against it.
std::vector<Scene> makeScenes() {
  std::vector<Scene> scenes;
  {
    Scene s{"wall", "straight wall, pushed at it obliquely", {0.0, 0.0, 0.0}, {3.0, 1.0}, {}};
    s.world.addWall({1.2, -6.0}, {1.2, 6.0}, 0.1);
    scenes.push_back(s);
  }
  {
    Scene s{"corner", "inside corner, pushed into it", {0.0, 0.0, 0.3}, {3.0, 3.0}, {}};
    s.world.addWall({1.2, -4.0}, {1.2, 1.2}, 0.1);
    s.world.addWall({-4.0, 1.2}, {1.2, 1.2}, 0.1);
    scenes.push_back(s);
  }
  {
    Scene s{"dead_end", "closed corridor 1.00 m wide, pushed into its end", {0.0, 0.0, 0.0},
            {5.0, 0.0}, {}};
    s.world.addWall({-2.0, 0.5}, {2.0, 0.5}, 0.1);
    s.world.addWall({-2.0, -0.5}, {2.0, -0.5}, 0.1);
    s.world.addWall({2.0, -0.55}, {2.0, 0.55}, 0.1);
    scenes.push_back(s);
  }
  {
    // Door of the footprint's width + 10 cm, approached off its axis and skewed.
    Scene s{"door", "door 0.90 m wide, approached 12 cm off its axis", {0.0, -0.12, 0.08},
            {4.0, 0.0}, {}};
    s.world.addWall({1.5, -6.0}, {1.5, -0.45}, 0.1);
    s.world.addWall({1.5, 0.45}, {1.5, 6.0}, 0.1);
    scenes.push_back(s);
  }
  {
    Scene s{"box", "box 0.6 m, pushed at off its centre", {0.0, 0.0, 0.0}, {4.0, 0.0}, {}};
    s.world.addBox({1.5, 0.30}, 0.6, 0.6);
    scenes.push_back(s);
  }
  {
    // The campaign's corridor gaps: 5 cm wider than the walker.
    Scene s{"gap", "gap 0.85 m between two boxes", {0.0, 0.04, 0.04}, {4.0, 0.0}, {}};
    s.world.addBox({1.5, 0.925}, 0.4, 1.0);
    s.world.addBox({1.5, -0.925}, 0.4, 1.0);
    scenes.push_back(s);
  }
  {
    Scene s{"clutter", "room with furniture, pushed across it", {0.0, 0.0, 0.0}, {4.5, 0.4}, {}};
    s.world.addWall({-1.0, -1.5}, {5.5, -1.5}, 0.1);
    s.world.addWall({-1.0, 1.5}, {5.5, 1.5}, 0.1);
    s.world.addWall({5.5, -1.5}, {5.5, 1.5}, 0.1);
    s.world.addBox({1.4, -0.6}, 0.5, 0.8);
    s.world.addCircle({1.5, 0.75}, 0.2);
    s.world.addBox({2.9, 0.5}, 0.6, 0.4, 0.4);
    s.world.addCircle({3.1, -0.6}, 0.25);
    s.world.addBox({4.3, -0.2}, 0.4, 0.9);
    scenes.push_back(s);
  }
  return scenes;
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// The SLSQP solver, timed, with the last instance it was given kept for a dump.
class ObservedSolver final : public OcpSolver {
 public:
  ObservedSolver(const OcpModel& model, const SolverSettings& settings, int max_points)
      : inner_(makeSlsqpSolver(model, settings, max_points)) {}

  void solve(const OcpData& data, const InputSequence& warm, OcpSolution& solution) override {
    data_ = data;
    warm_ = warm;
    const auto start = SteadyClock::now();
    inner_->solve(data, warm, solution);
    time_s_ = std::chrono::duration<double>(SteadyClock::now() - start).count();
    solved_ = true;
  }
  void setDeadline(SteadyClock::time_point deadline) override { inner_->setDeadline(deadline); }

  bool takeSolved() {
    const bool s = solved_;
    solved_ = false;
    return s;
  }
  double time_s() const { return time_s_; }
  const OcpData& data() const { return data_; }
  const InputSequence& warm() const { return warm_; }

 private:
  std::unique_ptr<OcpSolver> inner_;
  OcpData data_;
  InputSequence warm_;
  double time_s_ = 0.0;
  bool solved_ = false;
};

struct SceneStats {
  int periods = 0;
  int contact_periods = 0;
  int solves = 0;
  std::vector<double> solve_ms;
  std::vector<double> slsqp_runs;
  std::map<std::string, int> failures;  // status: message -> count
  int slack_solves = 0;
  double max_slack = 0.0;
  int fallbacks = 0;
  int guard_cuts = 0;
  int collisions = 0;
  double min_clearance = std::numeric_limits<double>::infinity();
  int dumped = 0;
};

struct Options {
  int seeds = 3;
  double duration_s = 30.0;
  double budget_s = 2.0;
  std::string scene;
  std::string dump_dir;
};

void runScene(const Scene& scene, int seed, const Options& o, SceneStats& stats) {
  CbmpcSettings cbmpc;
  cbmpc.solver.max_solve_time_s = o.budget_s;
  const LegModel legs;
  supervisor::SupervisorConfig config;
  config.controller = supervisor::ControllerKind::kCbmpc;
  config.cbmpc = cbmpc;
  config.timing = supervisor::TimingMode::kSimulated;
  config.fusion = trialFusionSettings(cbmpc, legs);
  const OcpModel model(cbmpc.ocp, cbmpc.footprint);
  auto observed = std::make_unique<ObservedSolver>(model, cbmpc.solver, cbmpc.ocp.max_obstacles);
  ObservedSolver* solver = observed.get();
  supervisor::ControlPeriodSupervisor period_supervisor(config, std::move(observed));

  std::mt19937 rng(static_cast<std::uint32_t>(seed) * 104729u + 17u);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const double force = std::array<double, 3>{15.0, 25.0, 40.0}[(seed - 1) % 3];
  const double phase = 2.0 * kPi * jitter(rng);
  WorldPose start = scene.start;
  start.x() += 0.02 * jitter(rng);
  start.y() += 0.02 * jitter(rng);
  start.z() += 0.02 * jitter(rng);

  LidarSim front(frontRightLidar(), static_cast<std::uint32_t>(seed) * 2u + 1u);
  LidarSim rear(rearLeftLidar(), static_cast<std::uint32_t>(seed) * 2u + 2u);
  OmniBaseSettings base_settings;
  constexpr double kStart = 1000.0;
  OmniBase base(base_settings, cbmpc.footprint, start, kStart);
  const double period = cbmpc.ocp.step_s;
  constexpr int kSubsteps = 4;
  const double dt = period / kSubsteps;
  const auto push = [&](double t, const WorldPose& pose) {
    const Eigen::Vector2d to_goal = scene.goal - pose.head<2>();
    const double distance = to_goal.norm();
    const Eigen::Vector2d e = distance > 1e-9 ? Eigen::Vector2d(to_goal / distance)
                                              : Eigen::Vector2d::UnitX();
    const Eigen::Vector2d n(-e.y(), e.x());
    const double probe = 0.6 * force * std::sin(2.0 * kPi * (t - kStart) / 5.0);
    const Eigen::Vector2d f_world = force * e + probe * n +
                                    Eigen::Vector2d(noise(rng), noise(rng));
    const double heading_error = wrapAngle(std::atan2(e.y(), e.x()) - pose.z());
    const double tau = std::clamp(6.0 * heading_error +
                                      3.0 * std::sin(2.0 * kPi * (t - kStart) / 7.0 + phase) +
                                      0.1 * noise(rng),
                                  -8.0, 8.0);
    const double c = std::cos(pose.z());
    const double s = std::sin(pose.z());
    return Wrench(c * f_world.x() + s * f_world.y(), -s * f_world.x() + c * f_world.y(), tau);
  };

  double t = kStart;
  const int periods = static_cast<int>(std::ceil(o.duration_s / period));
  for (int k = 0; k < periods; ++k) {
    if ((base.pose().head<2>() - scene.goal).norm() < 0.3) break;
    const perception::LaserScan front_scan = front.scan(scene.world, base.pose(), legs, t);
    const perception::LaserScan rear_scan = rear.scan(scene.world, base.pose(), legs, t);
    supervisor::PeriodInput in;
    in.armed = true;
    in.tf_available = true;
    in.lidars[0].scan = &front_scan;
    in.lidars[0].mount = front.settings().mount;
    in.lidars[1].scan = &rear_scan;
    in.lidars[1].mount = rear.settings().mount;
    for (supervisor::LidarInput& lidar : in.lidars) {
      lidar.sequence = static_cast<std::uint64_t>(k) + 1;
      lidar.age_s = 0.0;
    }
    in.wrench = push(t, base.pose());
    in.wrench_age_s = 0.0;
    in.measured_velocity = base.velocity();
    const supervisor::PeriodResult& p = period_supervisor.runPeriod(in);
    ++stats.periods;
    if (p.stoppable_fraction < 1.0) ++stats.guard_cuts;
    if (p.outcome == supervisor::PeriodOutcome::kControllerFallback) ++stats.fallbacks;
    if (solver->takeSolved() && p.step != nullptr) {
      const StepResult& r = *p.step;
      ++stats.solves;
      stats.solve_ms.push_back(1e3 * solver->time_s());
      stats.slsqp_runs.push_back(r.inner_solves);
      const bool failed = r.outcome == StepOutcome::kFallback;
      const bool slack = r.max_slack > 0.0;
      if (failed) stats.failures[std::string(toString(r.reason)) + ": " + r.message] += 1;
      if (slack) {
        ++stats.slack_solves;
        stats.max_slack = std::max(stats.max_slack, r.max_slack);
      }
      if ((failed || slack) && !o.dump_dir.empty() && stats.dumped < 40) {
        const std::string path = o.dump_dir + "/" + scene.name + "_s" + std::to_string(seed) +
                                 "_k" + std::to_string(k) + (failed ? "_fail" : "_slack") +
                                 ".ocp";
        std::ofstream out(path);
        writeOcpRecord(out, solver->data(), solver->warm());
        ++stats.dumped;
      }
    }
    for (int j = 0; j < kSubsteps; ++j) {
      base.step(scene.world, p.command, dt);
      t += dt;
      stats.min_clearance =
          std::min(stats.min_clearance, scene.world.clearance(base.pose(), cbmpc.footprint));
    }
    if (scene.world.clearance(base.pose(), cbmpc.footprint) < kContactClearance) {
      ++stats.contact_periods;
    }
  }
  stats.collisions += static_cast<int>(base.collisions().size());
}

}  // namespace

int main(int argc, char** argv) {
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seeds" && has_value) {
      o.seeds = std::atoi(argv[++i]);
    } else if (arg == "--duration" && has_value) {
      o.duration_s = std::atof(argv[++i]);
    } else if (arg == "--budget" && has_value) {
      o.budget_s = std::atof(argv[++i]);
    } else if (arg == "--scene" && has_value) {
      o.scene = argv[++i];
    } else if (arg == "--dump" && has_value) {
      o.dump_dir = argv[++i];
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (o.seeds < 1 || !(o.duration_s > 0.0) || !(o.budget_s > 0.0)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::vector<Scene> scenes = makeScenes();
  std::printf("contact scenes, %d runs of %.0f s each, solver budget %.3g s, 1 thread\n", o.seeds,
              o.duration_s, o.budget_s);
  std::printf("%-9s %6s %7s %8s %8s %8s %6s %5s %5s %6s %9s %6s %6s %9s\n", "scene", "solves",
              "contact", "p50 ms", "p99 ms", "max ms", "runs", "r p99", "r max", "failed",
              "slack", "s max", "guard", "min clear");
  std::map<std::string, int> all_failures;
  SceneStats total;
  bool found = false;
  for (const Scene& scene : scenes) {
    if (!o.scene.empty() && scene.name != o.scene) continue;
    found = true;
    SceneStats st;
    for (int seed = 1; seed <= o.seeds; ++seed) runScene(scene, seed, o, st);
    int failed = 0;
    for (const auto& f : st.failures) {
      failed += f.second;
      all_failures[scene.name + " | " + f.first] += f.second;
    }
    double runs_mean = 0.0;
    for (double r : st.slsqp_runs) runs_mean += r;
    runs_mean /= std::max<std::size_t>(st.slsqp_runs.size(), 1);
    std::printf("%-9s %6d %7d %8.2f %8.2f %8.2f %6.2f %5.0f %5.0f %6d %9d %6.2g %6d %9.3f\n",
                scene.name.c_str(), st.solves, st.contact_periods, percentile(st.solve_ms, 0.5),
                percentile(st.solve_ms, 0.99),
                st.solve_ms.empty() ? 0.0 : *std::max_element(st.solve_ms.begin(), st.solve_ms.end()),
                runs_mean, percentile(st.slsqp_runs, 0.99),
                st.slsqp_runs.empty() ? 0.0
                                      : *std::max_element(st.slsqp_runs.begin(), st.slsqp_runs.end()),
                failed, st.slack_solves, st.max_slack, st.guard_cuts, st.min_clearance);
    total.solve_ms.insert(total.solve_ms.end(), st.solve_ms.begin(), st.solve_ms.end());
    total.slsqp_runs.insert(total.slsqp_runs.end(), st.slsqp_runs.begin(), st.slsqp_runs.end());
    total.solves += st.solves;
    total.contact_periods += st.contact_periods;
    total.slack_solves += st.slack_solves;
    total.max_slack = std::max(total.max_slack, st.max_slack);
    total.collisions += st.collisions;
    total.guard_cuts += st.guard_cuts;
    total.min_clearance = std::min(total.min_clearance, st.min_clearance);
  }
  if (!found) {
    std::fprintf(stderr, "no scene named '%s'\n", o.scene.c_str());
    return 2;
  }
  int failed = 0;
  for (const auto& f : all_failures) failed += f.second;
  std::printf("%-9s %6d %7d %8.2f %8.2f %8.2f %6s %5.0f %5.0f %6d %9d %6.2g %6d %9.3f\n", "all",
              total.solves, total.contact_periods, percentile(total.solve_ms, 0.5),
              percentile(total.solve_ms, 0.99),
              total.solve_ms.empty() ? 0.0
                                     : *std::max_element(total.solve_ms.begin(), total.solve_ms.end()),
              "", percentile(total.slsqp_runs, 0.99),
              total.slsqp_runs.empty() ? 0.0
                                       : *std::max_element(total.slsqp_runs.begin(), total.slsqp_runs.end()),
              failed, total.slack_solves, total.max_slack, total.guard_cuts, total.min_clearance);
  std::printf("collisions: %d\n", total.collisions);
  for (const auto& f : all_failures) std::printf("  %4d  %s\n", f.second, f.first.c_str());
  return 0;
}
