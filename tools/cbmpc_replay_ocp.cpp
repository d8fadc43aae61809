// cbmpc_replay_ocp [--budget S] RECORD...
//
// Solves OCP records (core/ocp_record.h, written by cbmpc_bench_contact --dump) one by one with
// the default settings (Table II) and the SLSQP solver, and prints for each its status, the
// SLSQP runs, the slack used and the time: a failing step of a
// closed loop, alone, for a debugger or a regression test.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/ocp_record.h"
#include "iwander_cbmpc/core/ocp_solver.h"
#include "command_line.h"

namespace {

constexpr const char* kUsage =
    "usage: cbmpc_replay_ocp [--budget S] RECORD...\n"
    "Solves each OCP record with the default settings and prints status, SLSQP runs, slack\n"
    "and time. --budget sets solver.max_solve_time_s (default 2 s).\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace iwander_cbmpc;
  if (tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  CbmpcSettings settings;
  settings.solver.max_solve_time_s = 2.0;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--budget" && i + 1 < argc) {
      settings.solver.max_solve_time_s = std::atof(argv[++i]);
    } else if (!arg.empty() && arg[0] == '-') {
      std::fputs(kUsage, stderr);
      return 2;
    } else {
      paths.push_back(arg);
    }
  }
  if (paths.empty() || !(settings.solver.max_solve_time_s > 0.0)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  int failed = 0;
  for (const std::string& path : paths) {
    std::ifstream in(path);
    OcpRecord record;
    std::string error;
    if (!in || !readOcpRecord(in, record, error)) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), in ? error.c_str() : "cannot be read");
      return 2;
    }
    settings.ocp.horizon_steps = static_cast<int>(record.warm.size());
    settings.ocp.max_obstacles =
        std::max(settings.ocp.max_obstacles, static_cast<int>(record.data.obstacles.size()));
    const OcpModel model(settings.ocp, settings.footprint);
    const auto solver = makeSlsqpSolver(model, settings.solver, settings.ocp.max_obstacles);
    OcpSolution solution;
    const auto start = SteadyClock::now();
    solver->solve(record.data, record.warm, solution);
    const double ms = 1e3 * std::chrono::duration<double>(SteadyClock::now() - start).count();
    double slack = 0.0;
    for (double s : solution.slack) slack = std::max(slack, s);
    if (solution.status != SolveStatus::kConverged) ++failed;
    std::printf("%s: %s%s%s | runs %d rows %d evals %d | slack %.3g | violation %.2g | "
                "%.2f ms\n",
                path.c_str(), toString(solution.status), solution.message.empty() ? "" : ": ",
                solution.message.c_str(), solution.inner_solves, solution.max_working_rows,
                solution.evaluations, slack,
                solution.max_violation, ms);
  }
  std::printf("%d of %zu did not converge\n", failed, paths.size());
  return 0;
}
