// cbmpc_solve_instances INSTANCES.json RESULTS.json [--cold] [--limit K] [--set KEY=VALUE]...
//
// --set overrides a solver setting of cbmpc_settings by its field name (for tuning studies),
// e.g. --set working_set_margin=0.02.
//
// Solves every instance of an omni-cbf-mpc benchmark file (shared/bench/README.md) through the
// C API, with the file's own parameters, and writes the benchmark's result format. Each solve
// is timed from having the instance's data to having u and s, single threaded; the controller
// is created once (start-up work a running controller does once). Prints solve-time
// percentiles (core/percentile.h: numpy's "higher" method, as score.py) and the outcome counts.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "iwander_cbmpc/cbmpc.h"
#include "iwander_cbmpc/core/percentile.h"
#include "command_line.h"

namespace {

using iwander_cbmpc::percentile;
using nlohmann::json;

void readVector3(const json& j, double* out) {
  for (int d = 0; d < 3; ++d) out[d] = j.at(d).get<double>();
}

bool settingsFromParams(const json& p, cbmpc_settings& s, std::string& why) {
  if (cbmpc_default_settings(&s, sizeof s) != CBMPC_OK) {
    why = std::string("the C API library ") + cbmpc_version() + " refuses this header's settings";
    return false;
  }
  s.horizon_steps = p.at("N").get<int>();
  s.step_time = p.at("T").get<double>();
  readVector3(p.at("M"), s.admittance_mass);
  readVector3(p.at("D"), s.admittance_damping);
  readVector3(p.at("Q"), s.weight_tracking);
  readVector3(p.at("R"), s.weight_effort);
  readVector3(p.at("K"), s.weight_jerk);
  s.cbf_rate = p.at("gamma").get<double>();
  s.footprint_half_length = p.at("a").get<double>();
  s.footprint_half_width = p.at("b").get<double>();
  readVector3(p.at("u_max"), s.input_limit);
  s.slack_weight_linear = p.at("slack_lin").get<double>();
  s.slack_weight_quadratic = p.at("slack_quad").get<double>();
  // The core implements the standard four faces; refuse a file that defines others.
  const double normals[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const double offsets[4] = {s.footprint_half_length, s.footprint_half_length,
                             s.footprint_half_width, s.footprint_half_width};
  for (int j = 0; j < 4; ++j) {
    for (int c = 0; c < 2; ++c) {
      if (p.at("face_normals").at(j).at(c).get<double>() != normals[j][c]) {
        why = "face_normals differ from the footprint's four faces";
        return false;
      }
    }
    if (std::abs(p.at("face_offsets").at(j).get<double>() - offsets[j]) > 1e-12) {
      why = "face_offsets differ from (a, a, b, b)";
      return false;
    }
  }
  return true;
}

constexpr const char* kUsage =
    "usage: cbmpc_solve_instances INSTANCES.json RESULTS.json [--cold] [--limit K] "
    "[--set KEY=VALUE]...\n"
    "Solves every instance of an omni-cbf-mpc benchmark file through the C API with the file's\n"
    "own parameters, writes the benchmark's result format and prints solve-time percentiles\n"
    "and the outcome counts. --set overrides a solver setting of cbmpc_settings by its field\n"
    "name, e.g. --set working_set_margin=0.02.\n";

int usage() {
  std::cerr << kUsage;
  return 2;
}

// The solver's tuning knobs; model parameters always come from the instance file.
bool applyOverride(const std::string& assignment, cbmpc_settings& s) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return false;
  const std::string key = assignment.substr(0, eq);
  const double value = std::stod(assignment.substr(eq + 1));
  if (key == "working_set_margin") s.working_set_margin = value;
  else if (key == "relative_cost_tolerance") s.relative_cost_tolerance = value;
  else if (key == "inner_constraint_tolerance") s.inner_constraint_tolerance = value;
  else if (key == "bound_activation_ratio") s.bound_activation_ratio = value;
  else if (key == "max_outer_iterations") s.max_outer_iterations = static_cast<int>(value);
  else if (key == "max_inner_iterations") s.max_inner_iterations = static_cast<int>(value);
  else if (key == "max_solve_time") s.max_solve_time = value;
  else return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::cout << kUsage;
    return 0;
  }
  // An option in place of a file name is a usage error, not a file to open.
  if (argc < 3 || argv[1][0] == '-' || argv[2][0] == '-') return usage();
  const std::string in_path = argv[1];
  const std::string out_path = argv[2];
  bool cold = false;
  std::size_t limit = 0;
  std::vector<std::string> overrides;
  for (int i = 3; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cold") == 0) {
      cold = true;
    } else if (std::strcmp(argv[i], "--limit") == 0 && i + 1 < argc) {
      limit = static_cast<std::size_t>(std::stoul(argv[++i]));
    } else if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
      overrides.emplace_back(argv[++i]);
    } else {
      return usage();
    }
  }

  json doc;
  try {
    std::ifstream f(in_path);
    if (!f) throw std::runtime_error("cannot open " + in_path);
    doc = json::parse(f);
  } catch (const std::exception& e) {
    std::cerr << "cbmpc_solve_instances: " << e.what() << "\n";
    return 2;
  }

  cbmpc_settings settings;
  std::string why;
  int n = 0;
  std::size_t max_points = 0;
  const json& instances = doc.at("instances");
  try {
    if (!settingsFromParams(doc.at("params"), settings, why)) {
      std::cerr << "cbmpc_solve_instances: " << why << "\n";
      return 2;
    }
    n = settings.horizon_steps;
    for (const json& inst : instances) max_points = std::max(max_points, inst.at("obstacles").size());
  } catch (const std::exception& e) {
    std::cerr << "cbmpc_solve_instances: bad instance file: " << e.what() << "\n";
    return 2;
  }
  settings.max_obstacles = static_cast<int>(std::max<std::size_t>(max_points, 1));
  for (const std::string& o : overrides) {
    if (!applyOverride(o, settings)) {
      std::cerr << "cbmpc_solve_instances: unknown or malformed --set " << o << "\n";
      return 2;
    }
  }

  char message[512];
  cbmpc_controller* controller = nullptr;
  const cbmpc_status created = cbmpc_create(&settings, &controller, message, sizeof message);
  if (created != CBMPC_OK) {
    std::cerr << "cbmpc_solve_instances: " << cbmpc_status_string(created) << ": " << message
              << "\n";
    return 2;
  }

  const std::size_t count = limit > 0 ? std::min(limit, instances.size()) : instances.size();
  std::vector<double> reference(3 * (n + 1)), warm(3 * n), points(2 * max_points);
  std::vector<double> plan(3 * n), slack(n);
  std::vector<double> times;
  struct Row {
    double time_s;
    int inner_solves;
    int outcome;
    double max_slack;
    std::string status;
  };
  std::vector<Row> rows;
  json results = json::array();
  int outcome_count[3] = {0, 0, 0};
  int total_iterations = 0;
  for (std::size_t idx = 0; idx < count; ++idx) {
    const json& inst = instances[idx];
    // Parse first: file input is not part of the solve time.
    for (int k = 0; k <= n; ++k) readVector3(inst.at("x_ref").at(k), &reference[3 * k]);
    for (int k = 0; k < n; ++k) readVector3(inst.at("u_warm").at(k), &warm[3 * k]);
    const json& obstacles = inst.at("obstacles");
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      points[2 * i] = obstacles[i].at(0).get<double>();
      points[2 * i + 1] = obstacles[i].at(1).get<double>();
    }
    cbmpc_problem problem;
    problem.reference = reference.data();
    readVector3(inst.at("u_prev1"), problem.previous_input);
    readVector3(inst.at("u_prev2"), problem.previous_input2);
    problem.warm_start = cold ? nullptr : warm.data();
    problem.points = points.data();
    problem.n_points = obstacles.size();

    const auto start = std::chrono::steady_clock::now();
    const cbmpc_status status = cbmpc_solve_problem(controller, &problem);
    cbmpc_get_plan(controller, plan.data(), plan.size());
    cbmpc_get_slack(controller, slack.data(), slack.size());
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    cbmpc_step_info info;
    cbmpc_get_step_info(controller, &info);
    times.push_back(elapsed);
    outcome_count[info.outcome] += 1;
    total_iterations += info.iterations;
    json u = json::array();
    for (int k = 0; k < n; ++k) u.push_back({plan[3 * k], plan[3 * k + 1], plan[3 * k + 2]});
    std::string text = status == CBMPC_OK ? cbmpc_outcome_string(info.outcome)
                                          : std::string(cbmpc_last_error(controller));
    if (info.outcome == CBMPC_OUTCOME_FALLBACK) {
      text += std::string(": ") + cbmpc_fallback_reason_string(info.fallback_reason) + " (" +
              cbmpc_step_message(controller) + ")";
    }
    rows.push_back({elapsed, info.inner_solves, static_cast<int>(info.outcome), info.max_slack,
                    text});
    results.push_back({{"id", inst.at("id")},
                       {"status", text},
                       {"success", status == CBMPC_OK && info.outcome != CBMPC_OUTCOME_FALLBACK},
                       {"time_s", elapsed},
                       {"iters", info.iterations},
                       {"inner_solves", info.inner_solves},
                       {"working_rows", info.working_rows},
                       {"u", u},
                       {"s", slack}});
  }
  cbmpc_destroy(controller);

  std::ofstream out(out_path);
  out << json{{"solver", std::string("iwander_cbmpc ") + cbmpc_version() +
                             " (NLopt SLSQP, working set" + (cold ? ", cold)" : ", warm)")},
              {"results", results}}
             .dump(1);
  if (!out) {
    std::cerr << "cbmpc_solve_instances: cannot write " << out_path << "\n";
    return 2;
  }
  std::printf("%zu instances: solved %d, solved with slack %d, fallback %d; mean evaluations %.1f\n",
              count, outcome_count[0], outcome_count[1], outcome_count[2],
              count ? static_cast<double>(total_iterations) / count : 0.0);
  std::printf("solve time [ms]: p50 %.3f  p95 %.3f  p99 %.3f  max %.3f\n",
              1e3 * percentile(times, 0.50), 1e3 * percentile(times, 0.95),
              1e3 * percentile(times, 0.99), 1e3 * percentile(times, 1.0));
  // The slowest tenth: where the tail comes from.
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.time_s > b.time_s; });
  const std::size_t tenth = std::max<std::size_t>(1, rows.size() / 10);
  std::vector<double> tail_times;
  std::vector<double> tail_runs;
  int tail_fallbacks = 0;
  int tail_slack = 0;
  double tail_max_slack = 0.0;
  for (std::size_t i = 0; i < std::min(tenth, rows.size()); ++i) {
    tail_times.push_back(rows[i].time_s);
    tail_runs.push_back(rows[i].inner_solves);
    if (rows[i].outcome == CBMPC_OUTCOME_FALLBACK) ++tail_fallbacks;
    if (rows[i].max_slack > 0.0) ++tail_slack;
    tail_max_slack = std::max(tail_max_slack, rows[i].max_slack);
  }
  if (!rows.empty()) {
    double mean_runs = 0.0;
    for (double r : tail_runs) mean_runs += r;
    mean_runs /= static_cast<double>(tail_runs.size());
    std::printf("slowest %zu: time [ms] p50 %.3f  p99 %.3f  max %.3f; SLSQP runs mean %.2f  max %.0f;"
                " fallbacks %d; with slack %d (max %.3g)\n",
                tail_times.size(), 1e3 * percentile(tail_times, 0.50),
                1e3 * percentile(tail_times, 0.99), 1e3 * percentile(tail_times, 1.0), mean_runs,
                percentile(tail_runs, 1.0), tail_fallbacks, tail_slack, tail_max_slack);
  }
  return 0;
}
