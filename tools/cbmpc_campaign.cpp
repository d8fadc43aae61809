// cbmpc_campaign: the randomised safety campaign (sim/campaign.h), headless.
//
//   cbmpc_campaign [--episodes N (1000)] [--seed S (1)] [--jobs J (all cores)]
//                  [--timeout S (90)] [--max-solve-time S (0.05)] [--out DIR]
//                  [--only K[,K...]] [--trace DIR] [--inject-latency P] [--set KEY=VALUE]...
//
// Runs N seeded episodes (random world and user) with the CB-MPC and the admittance baseline,
// prints progress and a report (collisions, penetration, clearance distribution, slack, goal
// reached rate and time, why unreached episodes did not arrive), and writes DIR/episodes.csv.
// --only runs just the listed episodes (the same worlds and users as in the whole campaign);
// --trace writes each trial's 40 Hz time series to DIR/ep<K>_<controller>.csv.
// --inject-latency P delays a fraction P of the CB-MPC's solves by a seeded Pareto time
// (x_m 20 ms, shape 1.2; supervisor/solve_latency_injection.h): the deadline misses of a starved
// CPU, reproducibly. --set changes one CB-MPC setting from its default (tools/settings_override.h);
// the report's first line lists the changes.
// Exit status 1 if the CB-MPC collided, penetrated or froze in free space in any episode (or a
// trial failed), 2 on a usage error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/campaign.h"
#include "command_line.h"
#include "settings_override.h"

namespace {

using iwander_cbmpc::percentile;
using namespace iwander_cbmpc::sim;

constexpr const char* kUsage =
    "usage: cbmpc_campaign [--episodes N] [--seed S] [--jobs J] [--timeout S] "
    "[--max-solve-time S] [--out DIR] [--only K[,K...]] [--trace DIR] [--inject-latency P]\n"
    "       [--set KEY=VALUE]...\n"
    "The randomised safety campaign, headless: N seeded episodes (random world and user) with\n"
    "the CB-MPC and the admittance baseline; prints progress and a report, writes\n"
    "DIR/episodes.csv. Exit status 1 if the CB-MPC collided, penetrated or froze in free space\n"
    "in any episode (or a trial failed), 2 on a usage error. --inject-latency P delays a\n"
    "fraction P of the CB-MPC's solves by a seeded Pareto time (x_m 20 ms, shape 1.2).\n"
    "--set changes one CB-MPC setting from its default, keys as the node's parameters\n"
    "(ocp.corner_face_margin=0.01, ocp.row_face=largest_value, ocp.input_limit=1,1,1.5).\n";

int usage(const std::string& why) {
  std::fprintf(stderr, "cbmpc_campaign: %s\n%s", why.c_str(), kUsage);
  return 2;
}

struct Tally {
  int episodes = 0, reached = 0, collisions = 0, collided = 0, penetrated = 0, with_slack = 0;
  int errors = 0, fallbacks = 0, frozen = 0, freezes = 0, free_space_freezes = 0;
  long deadline_misses = 0, shifted_plan_periods = 0, brakes_below_floor = 0, guard_cuts = 0;
  std::map<std::string, int> unreached_by;
  double max_slack = 0.0, reached_time = 0.0;
  std::vector<double> clearance;
  void add(const TrialSummary& s, const StallReport& stalls, const std::string& unreached) {
    ++episodes;
    if (!s.error.empty()) {
      ++errors;
      return;
    }
    reached += s.reached_goal ? 1 : 0;
    if (s.reached_goal) reached_time += s.time_s;
    collisions += s.collisions;
    collided += s.collisions > 0 ? 1 : 0;
    penetrated += s.min_clearance_m < 0.0 ? 1 : 0;
    with_slack += s.max_slack > 0.0 ? 1 : 0;
    max_slack = std::max(max_slack, s.max_slack);
    fallbacks += s.fallbacks;
    deadline_misses += s.deadline_misses;
    shifted_plan_periods += s.shifted_plan_periods;
    brakes_below_floor += s.brakes_below_floor;
    guard_cuts += s.stopping_guard_periods;
    if (std::isfinite(s.min_clearance_m)) clearance.push_back(s.min_clearance_m);
    frozen += stalls.freezes > 0 ? 1 : 0;
    freezes += stalls.freezes;
    free_space_freezes += stalls.free_space_freezes;
    if (!unreached.empty()) ++unreached_by[unreached];
  }
};

void printTally(const char* name, const Tally& t) {
  std::printf(
      "%-11s reached %d/%d (%.1f %%, mean %.1f s) | collisions %d in %d episodes | penetration "
      "%d | min clearance p0 %.3f p5 %.3f p50 %.3f m | slack in %d episodes, max %.3g | "
      "fallbacks %d | deadline misses %ld (shifted plan %ld) | brakes below a floor %ld | "
      "stopping-guard cuts %ld | freezes %d in %d episodes (%d in free space) | errors %d\n",
      name, t.reached, t.episodes, t.episodes ? 100.0 * t.reached / t.episodes : 0.0,
      t.reached ? t.reached_time / t.reached : 0.0, t.collisions, t.collided, t.penetrated,
      percentile(t.clearance, 0.0), percentile(t.clearance, 0.05), percentile(t.clearance, 0.5),
      t.with_slack, t.max_slack, t.fallbacks, t.deadline_misses, t.shifted_plan_periods,
      t.brakes_below_floor, t.guard_cuts, t.freezes, t.frozen, t.free_space_freezes, t.errors);
  std::printf("%-11s unreached:", "");
  for (const char* why : {kUnreachedBlocked, kUnreachedFreeFreeze, kUnreachedObstacleFreeze,
                          kUnreachedUserStopped,
                          kUnreachedHeld, kUnreachedMoving}) {
    const auto it = t.unreached_by.find(why);
    std::printf(" %s %d%s", why, it == t.unreached_by.end() ? 0 : it->second,
                std::strcmp(why, kUnreachedMoving) == 0 ? "\n" : ",");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CampaignSettings settings;
  settings.episodes = 1000;
  settings.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string out_dir;
  std::string trace_dir;
  std::vector<std::string> overrides;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      const auto value = [&] { return iwander_cbmpc::tools::optionValue(argc, argv, i); };
      if (arg == "--episodes") {
        settings.episodes = std::atoi(value());
      } else if (arg == "--seed") {
        settings.seed = std::strtoull(value(), nullptr, 10);
      } else if (arg == "--jobs") {
        settings.jobs = std::atoi(value());
      } else if (arg == "--timeout") {
        settings.timeout_s = std::strtod(value(), nullptr);
      } else if (arg == "--max-solve-time") {
        settings.max_solve_time_s = std::strtod(value(), nullptr);
      } else if (arg == "--inject-latency") {
        settings.latency_injection.probability = std::strtod(value(), nullptr);
        if (!(settings.latency_injection.probability >= 0.0 &&
              settings.latency_injection.probability <= 1.0)) {
          return usage("--inject-latency takes a probability in [0, 1]");
        }
      } else if (arg == "--set") {
        overrides.push_back(value());
        iwander_cbmpc::tools::applySettingOverride(overrides.back(), settings.cbmpc);
      } else if (arg == "--out") {
        out_dir = value();
      } else if (arg == "--trace") {
        trace_dir = value();
      } else if (arg == "--only") {
        for (const char* p = value(); *p != '\0';) {
          char* end = nullptr;
          const long k = std::strtol(p, &end, 10);
          if (end == p || k < 1 || (*end != ',' && *end != '\0')) {
            return usage("--only takes episode numbers >= 1 separated by commas");
          }
          settings.only.push_back(static_cast<int>(k));
          p = *end == ',' ? end + 1 : end;
        }
      } else {
        return usage("unknown argument " + arg);
      }
    }
    iwander_cbmpc::tools::checkOverriddenSettings(settings.cbmpc);
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }
  if (settings.episodes < 1 || !(settings.timeout_s > 0.0) || !(settings.max_solve_time_s > 0.0)) {
    return usage("--episodes, --timeout and --max-solve-time must be positive");
  }
  TrialResultCallback write_trace;
  if (!trace_dir.empty()) {
    std::filesystem::create_directories(trace_dir);
    write_trace = [&trace_dir](const PlannedTrial& trial, const TrialResult& result) {
      const std::string path = trace_dir + "/" + trial.id + ".csv";
      if (!writeSamplesCsv(path, result.samples)) {
        throw std::runtime_error("cannot write " + path);
      }
    };
  }
  if (!settings.only.empty()) settings.episodes = static_cast<int>(settings.only.size());
  const auto started = std::chrono::steady_clock::now();
  std::printf("campaign: %d episodes x 2 controllers, seed %llu, %d jobs, timeout %.0f s, "
              "injected solve latency in %.0f %% of solves\n",
              settings.episodes, static_cast<unsigned long long>(settings.seed), settings.jobs,
              settings.timeout_s, 100.0 * settings.latency_injection.probability);
  for (const std::string& o : overrides) std::printf("campaign: CB-MPC setting %s\n", o.c_str());
  std::fflush(stdout);
  const std::size_t every = std::max<std::size_t>(1, 2 * settings.episodes / 20);
  std::vector<EpisodeOutcome> outcomes;
  try {
    outcomes =
        runCampaign(settings, [&](std::size_t done, std::size_t total, const TrialSummary& s) {
          if (done % every == 0 || done == total || s.collisions > 0) {
            const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                              started).count();
            std::printf("[%zu/%zu] %.0f s  %s %s%s\n", done, total, wall, s.id.c_str(),
                        s.reached_goal ? "reached" : "not reached",
                        s.collisions > 0 ? (" COLLISION x" + std::to_string(s.collisions)).c_str()
                                         : "");
            std::fflush(stdout);
          }
        }, write_trace);
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }

  Tally cbmpc, admittance;
  std::map<std::string, std::pair<Tally, Tally>> by_kind;
  for (const EpisodeOutcome& o : outcomes) {
    cbmpc.add(o.cbmpc, o.cbmpc_stalls, o.cbmpc_unreached);
    admittance.add(o.admittance, o.admittance_stalls, o.admittance_unreached);
    by_kind[toString(o.episode.kind)].first.add(o.cbmpc, o.cbmpc_stalls, o.cbmpc_unreached);
    by_kind[toString(o.episode.kind)].second.add(o.admittance, o.admittance_stalls,
                                                 o.admittance_unreached);
  }
  std::printf("\n== all %d episodes ==\n", settings.episodes);
  printTally("cbmpc", cbmpc);
  printTally("admittance", admittance);
  for (const auto& [kind, pair] : by_kind) {
    std::printf("== %s (%d) ==\n", kind.c_str(), pair.first.episodes);
    printTally("cbmpc", pair.first);
    printTally("admittance", pair.second);
  }
  for (const EpisodeOutcome& o : outcomes) {
    if (o.cbmpc_stalls.freezes > 0 || o.cbmpc.collisions > 0 ||
        o.cbmpc_unreached == kUnreachedMoving) {
      std::printf(
          "look at: %s (%s), cbmpc %s (%s), %d collisions, %d freezes (%d in free space; "
          "longest %.2f s from t = %.2f s at %.3f m), %.2f m from B, last fallback: %s\n",
          o.episode.world.name.c_str(), toString(o.episode.kind),
          o.cbmpc.reached_goal ? "reached" : "not reached", o.cbmpc_unreached.c_str(),
          o.cbmpc.collisions, o.cbmpc_stalls.freezes, o.cbmpc_stalls.free_space_freezes,
          o.cbmpc_stalls.longest_freeze_s, o.cbmpc_stalls.longest_freeze_at_s,
          o.cbmpc_stalls.longest_freeze_clearance, o.cbmpc.final_distance_m,
          o.cbmpc.last_fallback.c_str());
    }
  }
  std::printf("wall time %.0f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());

  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::ofstream csv(out_dir + "/episodes.csv");
    csv << "episode,kind,user,controller,reached,time_s,collisions,min_clearance_m,max_slack,"
           "fallbacks,deadline_misses,final_distance_m,unreached,stalled_s,held_s,free_stall_s,freezes,"
           "free_space_freezes,longest_freeze_s,error\n";
    for (const EpisodeOutcome& o : outcomes) {
      for (const auto* s : {&o.cbmpc, &o.admittance}) {
        const bool is_cbmpc = s == &o.cbmpc;
        const std::string& why = is_cbmpc ? o.cbmpc_unreached : o.admittance_unreached;
        const StallReport& st = is_cbmpc ? o.cbmpc_stalls : o.admittance_stalls;
        csv << o.episode.index << ',' << toString(o.episode.kind) << ','
            << toString(o.episode.behaviour) << ',' << toString(s->controller) << ','
            << (s->reached_goal ? 1 : 0) << ',' << s->time_s << ',' << s->collisions << ','
            << s->min_clearance_m << ',' << s->max_slack << ',' << s->fallbacks << ','
            << s->deadline_misses << ',' << s->final_distance_m << ',' << why << ',' << st.stalled_s << ',' << st.held_s
            << ',' << st.free_s << ',' << st.freezes << ',' << st.free_space_freezes << ','
            << st.longest_freeze_s << ',' << '"' << s->error << '"' << '\n';
      }
    }
  }
  // The target: no collision, no penetration, no freeze in free space. Freezes at an
  // obstacle are reported above and in the CSV (a known limitation, see the README).
  const bool safe = cbmpc.collisions == 0 && cbmpc.penetrated == 0 && cbmpc.errors == 0 &&
                    cbmpc.free_space_freezes == 0;
  std::printf("%s\n", safe ? "CB-MPC: no collision, no penetration, no freeze in free space"
                           : "CB-MPC: COLLISION, PENETRATION, FREEZE IN FREE SPACE OR ERROR "
                             "(see above)");
  return safe ? 0 : 1;
}
