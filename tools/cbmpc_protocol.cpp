// cbmpc_protocol: the paper's two experiments (Sec. IV) in the simulator, without ROS
// (sim/protocol.h): 12 simulated subjects x 2 controllers x (4 corridor + 4 obstacle) trials.
//
//   cbmpc_protocol --out DIR [--seed N] [--subjects N] [--jobs N] [--tasks corridor,obstacle]
//                  [--quick] [--worlds-dir DIR] [--max-solve-time S] [--no-timeseries]
//                  [--cost-terms reference_deviation|absolute]
//
//   --seed N        protocol seed (default 1): subjects, orders and every trial's noise
//   --subjects N    number of simulated subjects (default 12; --quick: 2)
//   --jobs N        worker threads (default: hardware threads)
//   --tasks LIST    comma-separated corridor, obstacle (default both; --quick: obstacle)
//   --quick         the small fixture of the integration test: 2 subjects, obstacle task
//                   (explicit --subjects / --tasks win)
//   --max-solve-time S   CB-MPC wall-clock budget per step (default 0.05 s, the controller's)
//   --no-timeseries      do not write DIR/timeseries
//   --cost-terms T       the CB-MPC's ocp.effort_term and ocp.jerk_term (default
//                        reference_deviation, the controller's; absolute: the paper's Eq. (3)
//                        read literally)
//
// Writes into DIR (created if missing):
//   subjects.csv    the drawn parameters and the controller order of each subject
//   trials.csv      one row per trial, plan order, deterministic columns only: the same seed
//                   gives a byte-identical file as long as no CB-MPC solve ran into its
//                   wall-clock budget (timing.csv: budget_steps; see sim/protocol.h)
//   timing.csv      solve-time percentiles, budget_steps and wall time per trial (machine
//                   dependent, hence kept out of trials.csv)
//   collisions.csv  every collision event: trial, time, last free pose, obstacle index
//   timeseries/<trial_id>.csv   the 40 Hz series (solve_ms is wall-clock time)
//   run_info.txt    seed, subjects, tasks, jobs, budget, cost terms, wall time
// Prints one progress line per trial and, at the end, the collisions per controller and
// condition beside the paper's Table I. Exit status: 0 on success, 1 when a trial failed or a
// file could not be written, 2 on a usage error.
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "iwander_cbmpc/sim/protocol.h"
#include "command_line.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

constexpr const char* kUsage =
    "usage: cbmpc_protocol --out DIR [--seed N] [--subjects N] [--jobs N] "
    "[--tasks corridor,obstacle] [--quick] [--worlds-dir DIR] [--max-solve-time S] "
    "[--cost-terms reference_deviation|absolute] "
    "[--no-timeseries]\n"
    "The paper's two experiments in simulation, without ROS: simulated subjects x 2 controllers\n"
    "x (corridor, obstacle) trials; writes subjects.csv, trials.csv, timing.csv, collisions.csv,\n"
    "timeseries/ and run_info.txt into DIR and prints the collisions beside the paper's Table I.\n"
    "Exit status 0 on success, 1 when a trial failed or a file could not be written, 2 on a\n"
    "usage error.\n";

int usage(const std::string& message) {
  std::fprintf(stderr, "cbmpc_protocol: %s\n%s", message.c_str(), kUsage);
  return 2;
}

bool makeDirectory(const std::string& path) {
  if (path.empty()) return false;
  // mkdir -p
  for (std::size_t pos = 1; pos <= path.size(); ++pos) {
    if (pos == path.size() || path[pos] == '/') {
      const std::string prefix = path.substr(0, pos);
      if (::mkdir(prefix.c_str(), 0755) != 0 && errno != EEXIST) return false;
    }
  }
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool parseUnsigned(const char* text, unsigned long long& value) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtoull(text, &end, 10);
  return errno == 0 && end != nullptr && *end == '\0';
}

std::string clock(double seconds) {
  if (!(seconds >= 0.0)) seconds = 0.0;
  const long s = static_cast<long>(seconds + 0.5);
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
  return buffer;
}

// Paper Table I, by condition (the no-obstacle condition is not in the table: no collision).
const std::map<std::string, std::pair<int, int>> kPaperCollisions = {
    {"corridor", {3, 1}}, {"45l", {4, 1}}, {"45r", {5, 0}}, {"front", {12, 0}}, {"none", {0, 0}}};

}  // namespace

int main(int argc, char** argv) {
  ProtocolSettings settings;
  std::string out_dir;
  std::string worlds_dir = IWANDER_WORLDS_DIR;
  bool quick = false;
  bool subjects_given = false;
  bool tasks_given = false;
  bool timeseries = true;
  unsigned hw = std::thread::hardware_concurrency();
  int jobs = hw > 0 ? static_cast<int>(hw) : 1;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      const auto value = [&] { return iwander_cbmpc::tools::optionValue(argc, argv, i); };
      unsigned long long n = 0;
      if (arg == "--quick") {
        quick = true;
      } else if (arg == "--no-timeseries") {
        timeseries = false;
      } else if (arg == "--out") {
        out_dir = value();
      } else if (arg == "--worlds-dir") {
        worlds_dir = value();
      } else if (arg == "--seed") {
        if (!parseUnsigned(value(), n)) return usage("--seed: a non-negative integer");
        settings.seed = n;
      } else if (arg == "--subjects") {
        if (!parseUnsigned(value(), n) || n < 1 || n > 1000) return usage("--subjects: 1 .. 1000");
        settings.subjects = static_cast<int>(n);
        subjects_given = true;
      } else if (arg == "--jobs") {
        if (!parseUnsigned(value(), n) || n < 1 || n > 256) return usage("--jobs: 1 .. 256");
        jobs = static_cast<int>(n);
      } else if (arg == "--tasks") {
        settings.tasks.clear();
        std::stringstream list(value());
        std::string item;
        while (std::getline(list, item, ',')) {
          ProtocolTask task;
          if (!parseProtocolTask(item, task)) return usage("--tasks: corridor,obstacle");
          settings.tasks.push_back(task);
        }
        if (settings.tasks.empty()) return usage("--tasks: corridor,obstacle");
        tasks_given = true;
      } else if (arg == "--max-solve-time") {
        const char* v = value();
        char* end = nullptr;
        const double s = std::strtod(v, &end);
        if (end == v || *end != '\0' || !(s > 0.0)) return usage("--max-solve-time: > 0 [s]");
        settings.base.cbmpc.solver.max_solve_time_s = s;
      } else if (arg == "--cost-terms") {
        InputPenalty terms;
        if (!parseInputPenalty(value(), terms)) {
          return usage("--cost-terms: reference_deviation or absolute");
        }
        settings.base.cbmpc.ocp.effort_term = terms;
        settings.base.cbmpc.ocp.jerk_term = terms;
      } else {
        return usage("unknown argument " + arg);
      }
    }
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }
  if (out_dir.empty()) return usage("--out DIR is required");
  if (quick) {
    if (!subjects_given) settings.subjects = 2;
    if (!tasks_given) settings.tasks = {ProtocolTask::kObstacle};
  }
  settings.base.record_samples = timeseries;

  ProtocolPlan plan;
  WorldLibrary worlds;
  try {
    plan = makePlan(settings);
    worlds = loadProtocolWorlds(worlds_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cbmpc_protocol: %s\n", e.what());
    return 2;
  }
  const std::string series_dir = out_dir + "/timeseries";
  if (!makeDirectory(out_dir) || (timeseries && !makeDirectory(series_dir))) {
    std::fprintf(stderr, "cbmpc_protocol: cannot create %s\n", out_dir.c_str());
    return 1;
  }

  std::string task_list;
  for (ProtocolTask t : settings.tasks) task_list += std::string(task_list.empty() ? "" : ",") +
                                                     toString(t);
  std::printf("cbmpc_protocol: seed %llu, %d subjects, tasks %s, %zu trials on %d jobs, "
              "CB-MPC budget %.3f s -> %s\n",
              static_cast<unsigned long long>(settings.seed), settings.subjects,
              task_list.c_str(), plan.trials.size(), jobs,
              settings.base.cbmpc.solver.max_solve_time_s, out_dir.c_str());
  std::fflush(stdout);

  {
    std::ofstream subjects(out_dir + "/subjects.csv");
    subjects << subjectCsvHeader() << '\n';
    for (const Subject& s : plan.subjects) subjects << subjectCsvRow(s) << '\n';
    if (!subjects) {
      std::fprintf(stderr, "cbmpc_protocol: cannot write subjects.csv\n");
      return 1;
    }
  }

  double total_cost = 0.0;
  std::map<std::string, double> cost_of;
  for (const PlannedTrial& t : plan.trials) {
    cost_of[t.id] = expectedCost(t);
    total_cost += cost_of[t.id];
  }
  double done_cost = 0.0;
  std::mutex write_errors_mutex;  // also guards collision_events
  std::vector<std::string> write_errors;
  const auto started = std::chrono::steady_clock::now();
  std::map<std::string, std::vector<CollisionEvent>> collision_events;
  const auto on_result = [&](const PlannedTrial& trial, const TrialResult& result) {
    if (!result.collisions.empty()) {
      std::lock_guard<std::mutex> lock(write_errors_mutex);
      std::vector<CollisionEvent>& events = collision_events[trial.id];
      for (CollisionEvent e : result.collisions) {
        e.time_s -= trial.settings.start_time_s;
        events.push_back(e);
      }
    }
    if (!timeseries) return;
    const std::string path = series_dir + "/" + trial.id + ".csv";
    if (!writeSamplesCsv(path, result.samples)) {
      std::lock_guard<std::mutex> lock(write_errors_mutex);
      write_errors.push_back(path);
    }
  };
  const auto on_progress = [&](std::size_t done, std::size_t total, const TrialSummary& s) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    done_cost += cost_of[s.id];
    const double eta = done_cost > 0.0 ? elapsed * (total_cost - done_cost) / done_cost : 0.0;
    if (!s.error.empty()) {
      std::printf("[%3zu/%zu] %s elapsed, ETA %s  %-34s ERROR %s\n", done, total,
                  clock(elapsed).c_str(), clock(eta).c_str(), s.id.c_str(), s.error.c_str());
    } else {
      std::printf("[%3zu/%zu] %s elapsed, ETA %s  %-34s %s %6.1f s, %d collision%s (%.1f s wall)\n",
                  done, total, clock(elapsed).c_str(), clock(eta).c_str(), s.id.c_str(),
                  s.reached_goal ? "reached" : "TIMEOUT", s.time_s, s.collisions,
                  s.collisions == 1 ? "" : "s", s.wall_s);
    }
    std::fflush(stdout);
  };
  const std::vector<TrialSummary> summaries =
      runTrials(plan.trials, worlds, jobs, on_result, on_progress);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  bool ok = write_errors.empty();
  for (const std::string& path : write_errors) {
    std::fprintf(stderr, "cbmpc_protocol: cannot write %s\n", path.c_str());
  }
  {
    std::ofstream trials(out_dir + "/trials.csv");
    std::ofstream timing(out_dir + "/timing.csv");
    std::ofstream collisions(out_dir + "/collisions.csv");
    trials << summaryCsvHeader() << '\n';
    timing << timingCsvHeader() << '\n';
    collisions << "trial_id,index,t,x,y,theta,obstacle\n";
    for (const TrialSummary& s : summaries) {
      trials << summaryCsvRow(s) << '\n';
      timing << timingCsvRow(s) << '\n';
      const auto events = collision_events.find(s.id);
      if (events == collision_events.end()) continue;
      int index = 0;
      for (const CollisionEvent& e : events->second) {
        char row[160];
        std::snprintf(row, sizeof row, ",%d,%.3f,%.5f,%.5f,%.5f,%d\n", ++index, e.time_s,
                      e.pose.x(), e.pose.y(), e.pose.z(), e.obstacle);
        collisions << s.id << row;
      }
    }
    if (!trials || !timing || !collisions) {
      std::fprintf(stderr, "cbmpc_protocol: cannot write the CSV files in %s\n", out_dir.c_str());
      ok = false;
    }
  }
  int budget_steps = 0;
  int budget_trials = 0;
  int failed = 0;
  int not_reached = 0;
  for (const TrialSummary& s : summaries) {
    budget_steps += s.budget_steps;
    budget_trials += s.budget_steps > 0 ? 1 : 0;
    failed += s.error.empty() ? 0 : 1;
    not_reached += (s.error.empty() && !s.reached_goal) ? 1 : 0;
  }
  {
    std::ofstream info(out_dir + "/run_info.txt");
    info << "seed " << settings.seed << "\nsubjects " << settings.subjects << "\ntasks "
         << task_list << "\ntrials " << plan.trials.size() << "\njobs " << jobs
         << "\nmax_solve_time_s " << settings.base.cbmpc.solver.max_solve_time_s
         << "\neffort_term " << toString(settings.base.cbmpc.ocp.effort_term)
         << "\njerk_term " << toString(settings.base.cbmpc.ocp.jerk_term)
         << "\ncorridor_timeout_s " << settings.corridor_timeout_s << "\nobstacle_timeout_s "
         << settings.obstacle_timeout_s << "\nwall_s " << wall << "\nbudget_steps "
         << budget_steps << "\nbudget_trials " << budget_trials << "\nfailed " << failed
         << "\nnot_reached " << not_reached << '\n';
  }

  // Collisions per controller and condition, laid out like the paper's Table I.
  std::map<std::string, std::map<std::string, int>> table;  // controller -> condition -> n
  std::map<std::string, std::map<std::string, int>> trials_in;
  for (const TrialSummary& s : summaries) {
    table[toString(s.controller)][s.condition] += s.collisions;
    trials_in[toString(s.controller)][s.condition] += 1;
  }
  const std::vector<std::pair<std::string, std::string>> columns = {
      {"corridor", "Corridor"}, {"45l", "45 L"}, {"45r", "45 R"}, {"front", "Front"},
      {"none", "None"}};
  std::printf("\nCollisions per condition (simulated; paper Table I in brackets; trials per "
              "cell in the last line)\n%-22s", "controller");
  for (const auto& c : columns) std::printf(" %10s", c.second.c_str());
  std::printf(" %10s\n", "Total");
  for (const char* controller : {"admittance", "cbmpc"}) {
    const bool ac = std::strcmp(controller, "admittance") == 0;
    std::printf("%-22s", ac ? "AC (admittance)" : "CB-MPC");
    int total = 0;
    int paper_total = 0;
    for (const auto& c : columns) {
      const int n = table[controller][c.first];
      const auto& paper = kPaperCollisions.at(c.first);
      const int p = ac ? paper.first : paper.second;
      total += n;
      paper_total += p;
      char cell[32];
      if (trials_in[controller][c.first] > 0) {
        std::snprintf(cell, sizeof cell, "%d [%d]", n, p);
      } else {
        std::snprintf(cell, sizeof cell, "- [%d]", p);
      }
      std::printf(" %10s", cell);
    }
    char cell[32];
    std::snprintf(cell, sizeof cell, "%d [%d]", total, paper_total);
    std::printf(" %10s\n", cell);
  }
  std::printf("%-22s", "trials per cell");
  for (const auto& c : columns) std::printf(" %10d", trials_in["cbmpc"][c.first]);
  std::printf("\n\n%zu trials in %s wall (%d failed, %d did not reach the goal); %d CB-MPC steps "
              "in %d trials at >= 95 %% of the solve budget\n",
              summaries.size(), clock(wall).c_str(), failed, not_reached, budget_steps,
              budget_trials);
  if (failed > 0) ok = false;
  return ok ? 0 : 1;
}
