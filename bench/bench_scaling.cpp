// cbmpc_bench_scaling [--steps S]
//
// Step time of the CB-MPC against the number of obstacle points (0..100) and the horizon
// (N = 10..40). Each configuration runs a closed loop in a corridor 1.3 m wide with a user
// pushing forward while turning slightly, so the warm start, the working set and the active
// faces are those of a running controller; the first 10 steps are warm-up and not counted.
// Prints median, p90, p99 and max step time per configuration [ms], single threaded.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/closed_loop.h"
#include "../tools/command_line.h"

namespace {

using namespace iwander_cbmpc;

constexpr const char* kUsage =
    "usage: cbmpc_bench_scaling [--steps S]\n"
    "Step time of the CB-MPC against the number of obstacle points (0..100) and the horizon\n"
    "(N = 10..40), each a closed loop of S steps (default 110, the first 10 not counted) in a\n"
    "corridor 1.3 m wide with a user pushing forward while turning slightly. Prints median,\n"
    "p90, p99 and max step time per configuration [ms], single threaded.\n";

void bench(int horizon, int points, int steps) {
  CbmpcSettings settings;
  settings.ocp.horizon_steps = horizon;
  settings.ocp.max_obstacles = points;
  CbmpcController controller(settings);
  sim::PointWorld world(settings.footprint, 0.10);
  // Corridor walls 1.3 m apart with a box in the way, densely sampled so that any point count
  // up to 100 is filled.
  world.addWall(Point2(-2.0, 0.65), Point2(12.0, 0.65));
  world.addWall(Point2(-2.0, -0.65), Point2(12.0, -0.65));
  world.addBox(4.0, 0.25, 4.4, 0.65);
  const auto user = [](int, const sim::WorldPose&) { return Wrench(25.0, 0.0, 1.0); };
  const auto run = runClosedLoop(controller, world, sim::WorldPose::Zero(), user, steps, 0.0);
  std::vector<double> ms;
  for (std::size_t k = 10; k < run.steps.size(); ++k) ms.push_back(run.steps[k].solve_time_s * 1e3);
  std::printf("N %3d  N_obs %3d  steps %4zu  p50 %7.3f  p90 %7.3f  p99 %7.3f  max %7.3f ms  "
              "min clearance %.3f m  fallbacks %d\n",
              horizon, points, ms.size(), percentile(ms, 0.5), percentile(ms, 0.9),
              percentile(ms, 0.99), percentile(ms, 1.0), run.min_clearance, run.fallbacks);
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 110;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
      steps = std::atoi(argv[++i]);
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  std::printf("step time against N_obs (N = 20)\n");
  for (int points : {0, 5, 10, 20, 40, 60, 80, 100}) bench(20, points, steps);
  std::printf("step time against N (N_obs = 20)\n");
  for (int horizon : {10, 20, 30, 40}) bench(horizon, 20, steps);
  return 0;
}
