// cbmpc_sim_trial: whole simulator trials without ROS (the same loop as the tests and the
// protocol runner), one line of results per controller.
//
//   cbmpc_sim_trial [--world NAME|PATH] [--controller cbmpc|admittance|both]
//                   [--user blindfolded|sighted] [--reverse] [--seed N] [--timeout S]
//                   [--csv PREFIX] [--worlds-dir DIR]
//
// NAME is a file of config/worlds without .yaml. --reverse walks the task from B back to A.
// --csv writes PREFIX_<controller>.csv with the 40 Hz time series. Exit status: 0 when every
// CB-MPC run was collision-free, 1 otherwise, 2 on a usage error.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "command_line.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

constexpr const char* kUsage =
    "usage: cbmpc_sim_trial [--world NAME|PATH] [--controller cbmpc|admittance|both] "
    "[--user blindfolded|sighted] [--reverse] [--seed N] [--timeout S] [--csv PREFIX] "
    "[--worlds-dir DIR]\n"
    "Whole simulator trials without ROS, one line of results per controller. Exit status 0\n"
    "when every CB-MPC run was collision-free, 1 otherwise, 2 on a usage error.\n";

int usage(const std::string& message) {
  std::fprintf(stderr, "cbmpc_sim_trial: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string world_arg = "ab_front";
  std::string worlds_dir = IWANDER_WORLDS_DIR;
  std::string controllers = "both";
  std::string csv_prefix;
  TrialSettings settings;
  bool reverse = false;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      const auto value = [&] { return iwander_cbmpc::tools::optionValue(argc, argv, i); };
      if (arg == "--reverse") {
        reverse = true;
      } else if (arg == "--world") {
        world_arg = value();
      } else if (arg == "--worlds-dir") {
        worlds_dir = value();
      } else if (arg == "--controller") {
        controllers = value();
      } else if (arg == "--user") {
        if (!parseUserBehaviour(value(), settings.behaviour)) {
          return usage("--user: blindfolded|sighted");
        }
      } else if (arg == "--seed") {
        settings.seed = static_cast<std::uint32_t>(std::strtoul(value(), nullptr, 10));
      } else if (arg == "--timeout") {
        settings.timeout_s = std::strtod(value(), nullptr);
        if (!(settings.timeout_s > 0.0)) return usage("--timeout must be > 0");
      } else if (arg == "--csv") {
        csv_prefix = value();
      } else {
        return usage("unknown argument " + arg);
      }
    }
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }
  std::vector<ControllerKind> kinds;
  if (controllers == "both") {
    kinds = {ControllerKind::kCbmpc, ControllerKind::kAdmittance};
  } else {
    ControllerKind k;
    if (!parseControllerKind(controllers, k)) return usage("--controller: cbmpc|admittance|both");
    kinds = {k};
  }
  WorldFile world;
  try {
    const bool is_path = world_arg.find('/') != std::string::npos ||
                         world_arg.find(".yaml") != std::string::npos;
    world = loadWorldFile(is_path ? world_arg : worlds_dir + "/" + world_arg + ".yaml");
    if (reverse) world = reversed(world);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cbmpc_sim_trial: %s\n", e.what());
    return 2;
  }

  std::printf("world %s, %s user, seed %u, timeout %.0f s\n", world.name.c_str(),
              toString(settings.behaviour), settings.seed, settings.timeout_s);
  std::printf("%-11s %-8s %8s %10s %13s %9s %9s %11s %7s\n", "controller", "reached", "time s",
              "collisions", "min clear m", "max slack", "fallbacks", "solve p99ms", "RTF");
  bool cbmpc_safe = true;
  for (ControllerKind kind : kinds) {
    settings.controller = kind;
    settings.record_samples = !csv_prefix.empty();
    TrialResult r;
    const auto started = std::chrono::steady_clock::now();
    try {
      r = runTrial(world, settings);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cbmpc_sim_trial: %s\n", e.what());
      return 2;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::printf("%-11s %-8s %8.2f %10zu %13.3f %9.2e %9d %11.2f %6.1fx\n", toString(kind),
                r.reached_goal ? "yes" : "no", r.duration_s, r.collisions.size(),
                r.min_clearance, r.max_slack, r.fallbacks, percentile(r.solve_times_ms, 0.99),
                r.duration_s / wall);
    for (const CollisionEvent& c : r.collisions) {
      std::printf("  collision at t = %.2f s, pose (%.2f, %.2f, %.2f), obstacle %d\n",
                  c.time_s - settings.start_time_s, c.pose.x(), c.pose.y(), c.pose.z(),
                  c.obstacle);
    }
    if (!r.reached_goal) {
      std::printf("  stopped %.2f m from the goal at (%.2f, %.2f, %.2f)\n",
                  r.final_distance_to_goal, r.trajectory.back().x(), r.trajectory.back().y(),
                  r.trajectory.back().z());
    }
    if (!r.last_fallback.empty()) std::printf("  last fallback: %s\n", r.last_fallback.c_str());
    if (!csv_prefix.empty() &&
        !writeSamplesCsv(csv_prefix + "_" + toString(kind) + ".csv", r.samples)) {
      std::fprintf(stderr, "cbmpc_sim_trial: cannot write %s_%s.csv\n", csv_prefix.c_str(),
                   toString(kind));
      return 2;
    }
    if (kind == ControllerKind::kCbmpc && !r.collisions.empty()) cbmpc_safe = false;
  }
  return cbmpc_safe ? 0 : 1;
}
