// cbmpc_bench_closed_loop [--seeds N]
//
// Closed-loop speed of the whole simulator + controller loop, headless, one thread: both
// LiDARs ray-cast at 40 Hz, fusion, the controller every period, the base and the user, as in
// sim::runTrial (no time series kept). Prints, per world and controller, the real-time factor
// (simulated seconds per wall-clock second) of each trial as median and minimum over the
// seeds, and the controller step time p50 / p99 / max over all steps. The office world (a
// 50 x 50 m map_server map of 1000 x 1000 cells) also gets its load time (median and max of
// 5 loads), the grid's memory and the process's peak resident memory.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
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

// VmHWM of /proc/self/status [MB]; NaN where it cannot be read.
double peakResidentMegabytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return std::nan("");
}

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
                                {"u_corridor", true, UserBehaviour::kSighted},
                                {"office", false, UserBehaviour::kSighted}};
  std::printf("closed loop, headless, 1 thread, %d seeds per row\n", seeds);
  {
    std::vector<double> load_ms;
    std::size_t grid_bytes = 0;
    int width = 0, height = 0;
    for (int i = 0; i < 5; ++i) {
      const auto start = std::chrono::steady_clock::now();
      const WorldFile office = loadWorldFile(std::string(IWANDER_WORLDS_DIR) + "/office.yaml");
      load_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      const auto& grid = office.world.grids().front();
      grid_bytes = grid.memoryBytes();
      width = grid.width();
      height = grid.height();
    }
    std::printf("office world: load %.1f ms p50, %.1f ms max of 5; grid %d x %d cells, %.2f MB\n",
                percentile(load_ms, 0.5), *std::max_element(load_ms.begin(), load_ms.end()),
                width, height, grid_bytes / 1.0e6);
  }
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
        s.timeout_s = 200.0;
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
  std::printf("peak resident memory: %.1f MB\n", peakResidentMegabytes());
  return 0;
}
