// cbmpc_bench_closed_loop [--seeds N]
//
// Closed-loop speed of the whole simulator + controller loop, headless, one thread: both
// LiDARs ray-cast at 40 Hz, fusion, the controller every period, the base and the user, as in
// sim::runTrial (no time series kept). Prints, per world and controller, the real-time factor
// (simulated seconds per wall-clock second) of each trial as median and minimum over the
// seeds, and the controller step time p50 / p99 / max over all steps.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "../tools/command_line.h"

namespace {

using iwander_cbmpc::percentile;
using namespace iwander_cbmpc::sim;

constexpr const char* kUsage =
    "usage: cbmpc_bench_closed_loop [--seeds N]\n"
    "Closed-loop speed of the whole simulator + controller loop, headless, one thread (both\n"
    "LiDARs ray-cast at 40 Hz, fusion, the controller, the base and the user). Prints, per\n"
    "world and controller, the real-time factor of each trial as median and minimum over the\n"
    "N seeds (default 3), and the controller step time p50 / p99 / max over all steps.\n";

struct Case {
  std::string world;
  bool reverse;
  UserBehaviour behaviour;
};

}  // namespace

int main(int argc, char** argv) {
  int seeds = 3;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (seeds < 1) seeds = 1;
  const std::vector<Case> cases{{"ab_none", false, UserBehaviour::kBlindfolded},
                                {"ab_front", false, UserBehaviour::kBlindfolded},
                                {"ab_45r", false, UserBehaviour::kBlindfolded},
                                {"ab_45l", false, UserBehaviour::kBlindfolded},
                                {"u_corridor", false, UserBehaviour::kSighted},
                                {"u_corridor", true, UserBehaviour::kSighted}};
  std::printf("closed loop, headless, 1 thread, %d seeds per row\n", seeds);
  std::printf("%-20s %-11s %9s %9s %9s %10s %10s %10s\n", "world", "controller", "sim s",
              "RTF p50", "RTF min", "step p50ms", "step p99ms", "step max");
  double total_sim = 0.0;
  double total_wall = 0.0;
  for (const Case& c : cases) {
    WorldFile world = loadWorldFile(std::string(IWANDER_WORLDS_DIR) + "/" + c.world + ".yaml");
    if (c.reverse) world = reversed(world);
    for (ControllerKind kind : {ControllerKind::kCbmpc, ControllerKind::kAdmittance}) {
      std::vector<double> rtf;
      std::vector<double> steps;
      double sim_s = 0.0;
      for (int seed = 1; seed <= seeds; ++seed) {
        TrialSettings s;
        s.controller = kind;
        s.behaviour = c.behaviour;
        s.seed = static_cast<std::uint32_t>(seed);
        s.timeout_s = 120.0;
        s.record_samples = false;
        const auto start = std::chrono::steady_clock::now();
        const TrialResult r = runTrial(world, s);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        rtf.push_back(r.duration_s / wall);
        sim_s += r.duration_s;
        total_sim += r.duration_s;
        total_wall += wall;
        steps.insert(steps.end(), r.solve_times_ms.begin(), r.solve_times_ms.end());
      }
      std::printf("%-20s %-11s %9.1f %8.1fx %8.1fx %10.3f %10.3f %10.3f\n", world.name.c_str(),
                  toString(kind), sim_s / seeds, percentile(rtf, 0.5),
                  *std::min_element(rtf.begin(), rtf.end()), percentile(steps, 0.5),
                  percentile(steps, 0.99), *std::max_element(steps.begin(), steps.end()));
    }
  }
  std::printf("all trials: %.0f simulated s in %.1f wall s: %.1fx real time\n", total_sim,
              total_wall, total_sim / total_wall);
  return 0;
}
