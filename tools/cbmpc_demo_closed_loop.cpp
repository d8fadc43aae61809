// cbmpc_demo_closed_loop [--quiet]
//
// The core in closed loop, no ROS: a simulated user pushes the walker forward into a wall, and
// into a corner while turning. Prints, per step, the command, the clearance to the nearest
// point, the slack and the solve time, and a summary per scenario. Exit status 1 if the
// footprint ever reached a point, 2 on a usage error.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/closed_loop.h"
#include "command_line.h"

namespace {

using namespace iwander_cbmpc;
using sim::ClosedLoopRun;
using sim::PointWorld;
using sim::WorldPose;

struct Scenario {
  std::string name;
  std::vector<std::pair<Point2, Point2>> walls;
  Wrench push;  // world-frame force [N] and torque [N m], held for the whole run
  int steps;
};

constexpr const char* kUsage =
    "usage: cbmpc_demo_closed_loop [--quiet]\n"
    "The core in closed loop, no ROS: a simulated user pushes the walker into a wall, and into\n"
    "a corner while turning. Prints per step the command, the clearance, the slack and the\n"
    "solve time (not with --quiet) and a summary per scenario. Exit status 1 if the footprint\n"
    "ever reached a point, 2 on a usage error.\n";

bool runScenario(const Scenario& s, bool quiet) {
  const CbmpcSettings settings;  // paper Table II
  CbmpcController controller(settings);
  PointWorld world(settings.footprint, 0.10);  // LiDAR points thinned to 0.10 m
  for (const auto& w : s.walls) world.addWall(w.first, w.second);
  const auto user = [&](int, const WorldPose&) { return s.push; };
  const ClosedLoopRun run = runClosedLoop(controller, world, WorldPose::Zero(), user, s.steps, 0.0);

  std::printf("\n== %s: user pushes (%.0f N, %.0f N, %.0f N m) for %.1f s ==\n", s.name.c_str(),
              s.push.x(), s.push.y(), s.push.z(), s.steps * settings.ocp.step_s);
  if (!quiet) {
    std::printf("%6s %8s %8s %8s %10s %9s %9s  %s\n", "t [s]", "vx", "vy", "omega", "clear [m]",
                "slack", "solve ms", "outcome");
  }
  std::vector<double> times;
  for (const auto& st : run.steps) {
    times.push_back(st.solve_time_s * 1e3);
    if (!quiet) {
      std::printf("%6.1f %8.3f %8.3f %8.3f %10.3f %9.1e %9.2f  %s%s%s\n", st.time_s,
                  st.command.x(), st.command.y(), st.command.z(), st.clearance, st.max_slack,
                  st.solve_time_s * 1e3, toString(st.outcome),
                  st.outcome == StepOutcome::kFallback ? ": " : "",
                  st.outcome == StepOutcome::kFallback ? toString(st.reason) : "");
    }
  }
  const auto& last = run.steps.back();
  const bool safe = run.min_clearance >= 0.0;
  std::printf("summary %s: final pose (%.2f m, %.2f m, %.2f rad), min clearance %.3g m, "
              "max slack %.1e, fallbacks %d, solve time p50 %.2f ms p99 %.2f ms max %.2f ms: %s\n",
              s.name.c_str(), last.pose.x(), last.pose.y(), last.pose.z(), run.min_clearance,
              run.max_slack, run.fallbacks, percentile(times, 0.5), percentile(times, 0.99),
              percentile(times, 1.0), safe ? "no contact" : "CONTACT");
  return safe;
}

}  // namespace

int main(int argc, char** argv) {
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quiet") != 0) {
      std::fprintf(stderr, "cbmpc_demo_closed_loop: unknown argument %s\n%s", argv[i], kUsage);
      return 2;
    }
    quiet = true;
  }
  const std::vector<Scenario> scenarios = {
      {"wall ahead", {{Point2(1.5, -3.0), Point2(1.5, 3.0)}}, Wrench(30.0, 0.0, 0.0), 80},
      {"corner while turning",
       {{Point2(1.6, -3.0), Point2(1.6, 1.3)}, {Point2(-3.0, 1.3), Point2(1.6, 1.3)}},
       Wrench(25.0, 25.0, 4.0),
       80},
  };
  bool safe = true;
  for (const auto& s : scenarios) safe = runScenario(s, quiet) && safe;
  return safe ? 0 : 1;
}
