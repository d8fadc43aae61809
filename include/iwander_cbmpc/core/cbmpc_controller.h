// One control step of the CB-MPC (paper Fig. 2a): admittance reference from the user's wrench,
// OCP solved from the shifted previous plan, the plan re-checked against every exact CBF row,
// and the braking fallback whenever the plan cannot be trusted.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/ocp_model.h"
#include "iwander_cbmpc/core/ocp_solver.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/types.h"

namespace iwander_cbmpc {

enum class StepOutcome {
  kSolved,           ///< plan optimal for the hard problem, every CBF row holds without slack
  kSolvedWithSlack,  ///< plan of the slack-relaxed problem; some row uses its slack
  kFallback,         ///< the braking profile was commanded; see FallbackReason
};

enum class FallbackReason {
  kNone,
  kInvalidInput,    ///< non-finite wrench/velocity/points, too many points, bad dimensions
  kSolverFailure,   ///< NLopt failed, or the working set did not settle
  kTimeLimit,       ///< the solve budget ran out
  kNonFinite,       ///< the solver returned non-finite numbers
  kRecheckFailed,   ///< the plan violates an exact CBF row or an input bound
};

const char* toString(StepOutcome outcome);
const char* toString(FallbackReason reason);

/// What the controller needs each period; everything in the base frame at this instant.
struct StepInput {
  Wrench wrench = Wrench::Zero();        ///< user wrench on the base [N, N, N m]
  Input velocity = Input::Zero();        ///< measured base velocity, body frame [m/s, m/s, rad/s]
  PointList obstacles;                   ///< at most ocp.max_obstacles points [m]
  /// Empty (all measured samples), or what each obstacle stands for
  /// (perception::ScanFusion::obstacleKinds(); OcpData::point_kinds).
  PointKinds point_kinds;
  /// The last two commands the motors got (u_{-1}, u_{-2}), when the caller keeps the command
  /// history (supervisor/): then it is the only one, and a history other than the controller's
  /// own last command drops the warm start. Unset: the controller's own history.
  std::optional<std::array<Input, 2>> applied_history;
  /// The solve ends by this steady-clock instant (OcpSolver::setDeadline); unset: only
  /// solver.max_solve_time_s bounds it.
  std::optional<SteadyClock::time_point> deadline;
};

struct StepResult {
  Input command = Input::Zero();   ///< what goes to the motors
  StepOutcome outcome = StepOutcome::kFallback;
  FallbackReason reason = FallbackReason::kNone;
  std::string message;             ///< human-readable detail for logs and diagnostics

  InputSequence plan;              ///< u_0 .. u_{N-1} of the accepted plan (braking: empty)
  StateTrajectory predicted;       ///< x_0 .. x_N of the plan
  StateTrajectory reference;       ///< x_ref_0 .. x_ref_N
  std::vector<double> slack;       ///< s_0 .. s_{N-1}
  std::vector<int> active_faces;   ///< face imposed on point i at step k: [k * n_points + i]
  int point_count = 0;

  double min_clearance = 0.0;      ///< nearest point's distance to the footprint now [m]
  double min_predicted_barrier = 0.0;  ///< min over points and steps of h(x_k) [m]
  double max_slack = 0.0;
  int intrusions = 0;              ///< points inside the footprint at the start of the step
  double max_violation = 0.0;      ///< exact CBF/bound violation of the plan
  double cost = 0.0;
  int iterations = 0;              ///< SLSQP objective evaluations
  int inner_solves = 0;
  int working_rows = 0;
  double solve_time_s = 0.0;
};

/// After construction the controller makes no heap allocation of its own: every buffer is
/// sized for ocp.horizon_steps and ocp.max_obstacles here, and messages are formatted into
/// reserved storage. (NLopt allocates its work arrays inside each SLSQP run.)
class CbmpcController {
 public:
  /// `settings` must pass validate(); throws std::invalid_argument otherwise. `solver`
  /// defaults to the SLSQP working-set solver.
  explicit CbmpcController(const CbmpcSettings& settings,
                           std::unique_ptr<OcpSolver> solver = nullptr);

  const CbmpcSettings& settings() const { return settings_; }

  /// One period: reference, solve, re-check, command. Updates the history (u_{-1}, u_{-2})
  /// and the warm start. Never throws; on invalid input it brakes and says why.
  const StepResult& step(const StepInput& input);

  /// Solves one OCP with an explicit reference and history (the solver benchmark). Does not
  /// touch the controller's history. `warm` may be empty (zeros).
  const StepResult& solve(const OcpData& data, const InputSequence& warm);

  /// Forgets the history and the warm start (the walker is at rest).
  void reset();

  /// A period in which step() was not called (a supervisor braked): `applied` joins the history
  /// (u_{-1}, u_{-2}) as the command the motors got, and the warm start is dropped.
  void recordAppliedCommand(const Input& applied);

  /// The command of the last step() was changed before it reached the motors (a supervisor
  /// limited it): the history holds `applied` instead, and the warm start is dropped.
  void replaceLastCommand(const Input& applied);

  const StepResult& lastResult() const { return result_; }
  const Input& previousCommand() const { return previous_input_; }

 private:
  // `u1`, `u2`: the last two applied commands the braking profile starts from.
  void solveAndCheck(const InputSequence& warm, const Input& u1, const Input& u2);
  /// The braking profile from the history (clamped to the input limits) as the result.
  void brake(FallbackReason reason, const Input& previous_given, const Input& previous2_given);
  void brakeOnInvalidInput(const Input& previous, const Input& previous2);
  // Writes why the points are unusable into message_buffer_; false if they are usable.
  bool invalidObstacles(const PointList& points);
  bool invalidPointKinds(const PointKinds& kinds);
  void fillGeometry();
  void setMessage(const char* format, ...) __attribute__((format(printf, 2, 3)));
  /// Whether this step's reference starts its yaw rate from the model's own state
  /// (model_yaw_rate_) instead of `measured`; needs data_.obstacles and barrier_floor.
  bool yawFollowsModel(const Input& measured) const;

  /// The base turned as commanded when its measured yaw rate is within this of the last
  /// command [rad/s]: one period of the base's 2 rad/s^2 is 0.2 rad/s, and a command the
  /// base reached reads within the velocity estimate's noise.
  static constexpr double kYawFollowTolerance = 0.01;

  CbmpcSettings settings_;
  OcpModel model_;
  std::unique_ptr<OcpSolver> solver_;
  OcpData data_;
  OcpSolution solution_;
  InputSequence warm_;
  StepResult result_;
  Input previous_input_ = Input::Zero();
  Input previous_input2_ = Input::Zero();
  /// The admittance model's velocities at steps 1 .. N of this step's reference.
  InputSequence reference_velocities_;
  /// The admittance model's yaw rate one period on from the last step's reference start, and
  /// whether the last period was such a step (not a brake, and its command was applied).
  double model_yaw_rate_ = 0.0;
  bool model_yaw_rate_valid_ = false;
  InputSequence zero_warm_;
  char message_buffer_[256] = {};
};

}  // namespace iwander_cbmpc
