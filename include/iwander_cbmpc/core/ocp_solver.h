// Solvers of the CB-MPC OCP (ocp_model.h). The controller talks to the interface, so a test
// can put a failing or lying solver behind it and watch the controller's re-check and fallback.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/ocp_model.h"
#include "iwander_cbmpc/core/settings.h"

namespace iwander_cbmpc {

enum class SolveStatus {
  kConverged,         ///< the working set settled and the plan passed the exact check
  kOuterLimit,        ///< the working set did not settle within max_outer_iterations
  kTimeLimit,         ///< max_solve_time_s ran out, or the caller's deadline passed
  kNumericalFailure,  ///< NLopt failed or returned non-finite numbers
};

const char* toString(SolveStatus status);

struct OcpSolution {
  InputSequence inputs;        ///< u_0 .. u_{N-1}
  std::vector<double> slack;   ///< s_0 .. s_{N-1} (all 0 unless the slack was needed)
  Rollout rollout;             ///< states of `inputs`
  SolveStatus status = SolveStatus::kNumericalFailure;
  std::string message;         ///< why, when status is not kConverged
  double cost = 0.0;           ///< J(u, s)
  double max_violation = 0.0;  ///< exact violation (OcpModel::maxViolation)
  /// The slack formulation was solved: only when the hard problem gave no exactly feasible
  /// plan at all (for static points outside their floors it always has one, u = 0).
  bool used_slack = false;
  /// Not settled (kOuterLimit, kTimeLimit), but `inputs` is the last plan that passed the exact
  /// check: a solved iterate or the shifted previous plan, never u = 0 put in for want of one.
  bool anchor_plan = false;
  int evaluations = 0;         ///< SLSQP objective evaluations, all inner solves
  int inner_solves = 0;        ///< SLSQP runs (outer working-set iterations)
  int max_working_rows = 0;    ///< most CBF rows handed to one SLSQP run
};

using SteadyClock = std::chrono::steady_clock;

class OcpSolver {
 public:
  virtual ~OcpSolver() = default;
  /// Solves `data` from the warm start `warm` (N inputs). Never throws.
  virtual void solve(const OcpData& data, const InputSequence& warm, OcpSolution& solution) = 0;
  /// The solves that follow end by `deadline` (steady clock) or at their own budget, whichever
  /// comes first; SteadyClock::time_point::max() lifts it. A solver that cannot stop early may
  /// ignore it: the caller (supervisor/) measures the time itself and never uses a late plan.
  virtual void setDeadline(SteadyClock::time_point deadline) { (void)deadline; }
};

/// NLopt LD_SLSQP on a preconditioned single-shooting formulation inside a checked working
/// set. See the implementation for the steps and why each is there.
std::unique_ptr<OcpSolver> makeSlsqpSolver(const OcpModel& model, const SolverSettings& settings,
                                           int max_obstacles);

}  // namespace iwander_cbmpc
