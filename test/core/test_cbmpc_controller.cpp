// The controller's contracts: it follows a free push, re-checks whatever the solver returns,
// brakes within the limits on every kind of failure, rejects bad input with a reason, and lets
// a point that is already inside the footprint only move outward.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/core/braking.h"
#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/kinematics.h"

namespace {

using namespace iwander_cbmpc;

// Timing belongs to the benchmarks: on a loaded CI machine the 50 ms budget must not turn a
// solve into a braking fallback and make these tests flaky.
CbmpcSettings relaxedSettings() {
  CbmpcSettings s;
  s.solver.max_solve_time_s = 2.0;
  return s;
}

// A solver whose answer the test scripts: failure, non-finite numbers, or a confident lie.
class ScriptedSolver final : public OcpSolver {
 public:
  enum class Mode { kFail, kNaN, kLie, kTimeLimit };
  explicit ScriptedSolver(Mode mode) : mode_(mode) {}
  void solve(const OcpData& data, const InputSequence& warm, OcpSolution& sol) override {
    (void)data;
    sol.inputs.assign(warm.size(), Input::Zero());
    sol.slack.assign(warm.size(), 0.0);
    sol.status = SolveStatus::kConverged;
    switch (mode_) {
      case Mode::kFail:
        sol.status = SolveStatus::kNumericalFailure;
        sol.message = "scripted failure";
        break;
      case Mode::kTimeLimit:
        sol.status = SolveStatus::kTimeLimit;
        sol.message = "scripted time out";
        break;
      case Mode::kNaN:
        sol.inputs[0].x() = std::numeric_limits<double>::quiet_NaN();
        break;
      case Mode::kLie:
        // Full speed ahead, claimed converged: drives through any point in front.
        for (auto& u : sol.inputs) u = Input(1.0, 0.0, 0.0);
        break;
    }
  }

 private:
  Mode mode_;
};

StepInput forwardPush(double force) {
  StepInput in;
  in.wrench = Wrench(force, 0.0, 0.0);
  return in;
}

// Drives the controller forward at speed for a few steps, feeding back its command.
void driveForward(CbmpcController& c, int steps) {
  StepInput in = forwardPush(30.0);
  for (int k = 0; k < steps; ++k) {
    in.velocity = c.previousCommand();
    c.step(in);
  }
}

TEST(CbmpcController, FollowsFreePushAndReportsTheStep) {
  const CbmpcSettings settings = relaxedSettings();
  CbmpcController c(settings);
  const StepResult& r = c.step(forwardPush(20.0));
  EXPECT_EQ(r.outcome, StepOutcome::kSolved);
  EXPECT_EQ(r.reason, FallbackReason::kNone);
  EXPECT_GT(r.command.x(), 0.0);
  EXPECT_NEAR(r.command.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.command.z(), 0.0, 1e-9);
  ASSERT_EQ(r.plan.size(), 20u);
  ASSERT_EQ(r.predicted.size(), 21u);
  ASSERT_EQ(r.reference.size(), 21u);
  // The reference of the deviation terms: the Euler rollout of the model's velocities.
  StateTrajectory rk4, expected;
  InputSequence velocities, inputs;
  admittanceReference(settings.admittance, Wrench(20.0, 0.0, 0.0), Input::Zero(), 0.1, 20, rk4,
                      &velocities);
  referenceInputs(velocities, 0.1, inputs, expected);
  for (int k = 0; k <= 20; ++k) EXPECT_NEAR((r.reference[k] - expected[k]).norm(), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(r.min_clearance));  // no points
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_GT(r.iterations, 0);
}

TEST(CbmpcController, StopsShortOfAWallAhead) {
  CbmpcController c{relaxedSettings()};
  StepInput in = forwardPush(30.0);
  for (double y = -1.0; y <= 1.0; y += 0.1) in.obstacles.emplace_back(0.50, y);  // 5 cm ahead
  in.obstacles.resize(20);
  const StepResult& r = c.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kSolved);
  // gamma h_0 = 0.05 m/s bounds the approach speed at k = 0.
  EXPECT_LE(r.command.x(), 0.05 + 1e-6);
  EXPECT_NEAR(r.min_clearance, 0.05, 1e-12);
  for (int face : r.active_faces) EXPECT_GE(face, 0);
  EXPECT_LE(r.max_violation, 1e-6);
}

// The real solver until the test flips `fail`; then a numerical failure on every call.
class SwitchableSolver final : public OcpSolver {
 public:
  SwitchableSolver(const CbmpcSettings& s, const bool* fail)
      : real_(makeSlsqpSolver(OcpModel(s.ocp, s.footprint), s.solver, s.ocp.max_obstacles)),
        fail_(fail) {}
  void solve(const OcpData& data, const InputSequence& warm, OcpSolution& sol) override {
    if (!*fail_) return real_->solve(data, warm, sol);
    failing_.solve(data, warm, sol);
  }

 private:
  std::unique_ptr<OcpSolver> real_;
  ScriptedSolver failing_{ScriptedSolver::Mode::kFail};
  const bool* fail_;
};

TEST(CbmpcController, SolverFailureBrakesWithinLimits) {
  const CbmpcSettings settings = relaxedSettings();
  bool fail = false;
  CbmpcController c(settings, std::make_unique<SwitchableSolver>(settings, &fail));
  driveForward(c, 15);
  Input u1 = c.previousCommand();
  ASSERT_GT(u1.x(), 0.3);
  Input u2 = u1;  // one more healthy step gives the true u_{-2}
  StepInput in = forwardPush(30.0);
  in.velocity = u1;
  u2 = u1;
  u1 = c.step(in).command;

  fail = true;
  const StepResult& first = c.step(in);
  EXPECT_EQ(first.outcome, StepOutcome::kFallback);
  EXPECT_EQ(first.reason, FallbackReason::kSolverFailure);
  EXPECT_NE(first.message.find("scripted failure"), std::string::npos);
  EXPECT_EQ(first.command, brakingCommand(settings.braking, u1, u2, 0.1));

  // Keep failing: the walker comes to rest within the deceleration and jerk limits (the jerk
  // limit applies from the moment braking starts: a positive acceleration is cut at once).
  double prev_accel = std::min((u1.x() - u2.x()) / 0.1, 0.0);
  Input u = first.command;
  int steps = 1;
  for (;; ++steps) {
    const double accel = (u.x() - u1.x()) / 0.1;
    EXPECT_LE(std::abs(accel), settings.braking.deceleration.x() + 1e-9) << "step " << steps;
    EXPECT_LE(std::abs(accel - prev_accel) / 0.1, settings.braking.jerk.x() + 1e-9)
        << "step " << steps;
    EXPECT_LE(u.x(), u1.x() + 1e-12) << "braking never speeds up";
    EXPECT_GE(u.x(), 0.0) << "braking never reverses";
    if (u.norm() == 0.0 || steps >= 100) break;
    prev_accel = accel;
    u2 = u1;
    u1 = u;
    in.velocity = u;
    u = c.step(in).command;
    EXPECT_EQ(c.lastResult().outcome, StepOutcome::kFallback);
  }
  EXPECT_EQ(u.norm(), 0.0);
  EXPECT_LT(steps, 30);  // ~0.6 m/s at 1 m/s^2 with a 4 m/s^3 ramp: about 1 s

  // The solver recovers: the controller follows the push again.
  fail = false;
  in.velocity = u;
  EXPECT_EQ(c.step(in).outcome, StepOutcome::kSolved);
  EXPECT_GT(c.lastResult().command.x(), 0.0);
}

TEST(CbmpcController, TimeLimitBrakes) {
  CbmpcController c(relaxedSettings(),
                    std::make_unique<ScriptedSolver>(ScriptedSolver::Mode::kTimeLimit));
  const StepResult& r = c.step(forwardPush(20.0));
  EXPECT_EQ(r.outcome, StepOutcome::kFallback);
  EXPECT_EQ(r.reason, FallbackReason::kTimeLimit);
  EXPECT_EQ(r.command, Input::Zero());  // from rest, braking stays at rest
}

TEST(CbmpcController, NonFiniteSolverOutputBrakes) {
  CbmpcController c(relaxedSettings(), std::make_unique<ScriptedSolver>(ScriptedSolver::Mode::kNaN));
  const StepResult& r = c.step(forwardPush(20.0));
  EXPECT_EQ(r.outcome, StepOutcome::kFallback);
  EXPECT_EQ(r.reason, FallbackReason::kNonFinite);
  EXPECT_TRUE(r.command.allFinite());
}

TEST(CbmpcController, ReChecksAConfidentSolver) {
  CbmpcController c(relaxedSettings(), std::make_unique<ScriptedSolver>(ScriptedSolver::Mode::kLie));
  StepInput in = forwardPush(20.0);
  const StepResult& free = c.step(in);
  EXPECT_EQ(free.outcome, StepOutcome::kSolved);  // the lie is harmless without points
  in.obstacles.emplace_back(0.6, 0.0);
  const StepResult& r = c.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kFallback);
  EXPECT_EQ(r.reason, FallbackReason::kRecheckFailed);
  EXPECT_LT(r.command.x(), 1.0);
}

TEST(CbmpcController, RejectsBadInputWithAReason) {
  const CbmpcSettings settings = relaxedSettings();
  CbmpcController c(settings);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  StepInput bad_wrench = forwardPush(nan);
  EXPECT_EQ(c.step(bad_wrench).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("wrench"), std::string::npos);

  StepInput bad_velocity = forwardPush(10.0);
  bad_velocity.velocity.z() = inf;
  EXPECT_EQ(c.step(bad_velocity).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("velocity"), std::string::npos);

  StepInput bad_point = forwardPush(10.0);
  bad_point.obstacles.emplace_back(1.0, inf);
  EXPECT_EQ(c.step(bad_point).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("point 0"), std::string::npos);

  StepInput too_many = forwardPush(10.0);
  too_many.obstacles.assign(settings.ocp.max_obstacles + 1, Point2(3.0, 3.0));
  EXPECT_EQ(c.step(too_many).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("max_obstacles"), std::string::npos);
  EXPECT_EQ(c.lastResult().outcome, StepOutcome::kFallback);
  EXPECT_TRUE(c.lastResult().command.allFinite());

  // solve()'s own problem data: a NaN yaw band, or a band without its N reference yaw rates.
  OcpData data;
  data.reference.assign(settings.ocp.horizon_steps + 1, State::Zero());
  data.yaw_band = nan;
  EXPECT_EQ(c.solve(data, {}).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("yaw_band"), std::string::npos);
  data.yaw_band = 0.0;
  data.yaw_rate_reference.assign(3, 0.0);
  EXPECT_EQ(c.solve(data, {}).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("yaw_rate_reference"), std::string::npos);
  data.yaw_rate_reference.assign(settings.ocp.horizon_steps, 0.0);
  data.yaw_rate_reference[4] = inf;
  EXPECT_EQ(c.solve(data, {}).reason, FallbackReason::kInvalidInput);
  EXPECT_NE(c.lastResult().message.find("yaw_rate_reference 4"), std::string::npos);
  data.yaw_rate_reference[4] = 0.0;
  EXPECT_NE(c.solve(data, {}).outcome, StepOutcome::kFallback);
}

TEST(CbmpcController, InvalidSettingsThrow) {
  CbmpcSettings s = relaxedSettings();
  s.ocp.cbf_rate = -1.0;
  EXPECT_THROW(CbmpcController{s}, std::invalid_argument);
  s = relaxedSettings();
  s.ocp.step_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CbmpcController{s}, std::invalid_argument);
}

TEST(CbmpcController, PointInsideMayOnlyMoveOutward) {
  CbmpcController c{relaxedSettings()};
  StepInput in = forwardPush(30.0);
  in.obstacles.emplace_back(0.40, 0.0);  // 5 cm inside the front face
  const StepResult& forward = c.step(in);
  EXPECT_EQ(forward.intrusions, 1);
  EXPECT_NEAR(forward.min_clearance, -0.05, 1e-12);
  EXPECT_NE(forward.outcome, StepOutcome::kFallback);
  EXPECT_LE(forward.command.x(), 1e-6) << "must not drive deeper into the point";

  c.reset();
  in.wrench = Wrench(-30.0, 0.0, 0.0);
  const StepResult& backward = c.step(in);
  EXPECT_EQ(backward.intrusions, 1);
  EXPECT_NE(backward.outcome, StepOutcome::kFallback);
  EXPECT_LT(backward.command.x(), -1e-3) << "moving away from the point is allowed";
}

TEST(CbmpcController, EvenACheapSlackIsNotUsedWhileTheHardProblemIsFeasible) {
  // With a slack far cheaper than the tracking error the penalised optimum would relax the
  // wall's rows and let the plan come closer to it. The hard problem is feasible (u = 0 is), so
  // the plan keeps every row without slack, exactly as with the default weights.
  CbmpcSettings s = relaxedSettings();
  s.ocp.slack_weight_linear = 0.01;
  s.ocp.slack_weight_quadratic = 1.0;
  CbmpcController c(s);
  StepInput in = forwardPush(40.0);
  for (double y = -0.6; y <= 0.6; y += 0.1) in.obstacles.emplace_back(0.55, y);
  const StepResult& r = c.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kSolved);
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_LE(r.max_violation, 1e-6);
  CbmpcController hard{relaxedSettings()};
  EXPECT_NEAR(r.min_predicted_barrier, hard.step(in).min_predicted_barrier, 1e-6);
}

TEST(CbmpcController, DefaultSlackStaysZeroAgainstAWall) {
  CbmpcController c{relaxedSettings()};
  StepInput in = forwardPush(40.0);
  for (double y = -0.6; y <= 0.6; y += 0.1) in.obstacles.emplace_back(0.55, y);
  const StepResult& r = c.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kSolved);
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_LT(r.min_predicted_barrier, 0.05);  // the wall's rows bind
}

}  // namespace

namespace {

TEST(CbmpcController, AppliedCommandsOverrideTheHistory) {
  CbmpcController c{relaxedSettings()};
  driveForward(c, 5);
  const Input last = c.previousCommand();
  ASSERT_GT(last.x(), 0.05);
  c.replaceLastCommand(Input(0.01, 0.0, 0.0));
  EXPECT_EQ(c.previousCommand(), Input(0.01, 0.0, 0.0));
  c.recordAppliedCommand(Input::Zero());
  EXPECT_EQ(c.previousCommand(), Input::Zero());
  // The jerk term now starts from the recorded history: from (0, 0.01) the next command stays
  // far below the speed the walker had before.
  StepInput in = forwardPush(30.0);
  EXPECT_LT(c.step(in).command.x(), last.x());
  c.recordAppliedCommand(Input::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(c.previousCommand(), Input::Zero());
}

}  // namespace

namespace {

TEST(CbmpcController, OutOfTimeUsesTheLastExactlyFeasiblePlan) {
  // A budget too small for any SLSQP run: the shifted previous plan (the warm start), checked
  // exactly, is commanded instead of braking; an infeasible warm start still brakes.
  CbmpcSettings s;
  s.solver.max_solve_time_s = 1e-9;
  CbmpcController c(s);
  OcpData data;
  admittanceReference(s.admittance, Wrench(20.0, 0.0, 0.0), Input::Zero(), 0.1, 20, data.reference);
  data.obstacles.emplace_back(3.0, 0.0);
  const InputSequence gentle(20, Input(0.2, 0.0, 0.0));  // far from the point: feasible
  const StepResult& ok = c.solve(data, gentle);
  EXPECT_EQ(ok.outcome, StepOutcome::kSolved);
  EXPECT_EQ(ok.command, Input(0.2, 0.0, 0.0));
  EXPECT_NE(ok.message.find("last exactly feasible plan"), std::string::npos);

  data.obstacles[0] = Point2(0.5, 0.0);                  // 5 cm ahead: 1 m/s crosses it
  const InputSequence reckless(20, Input(1.0, 0.0, 0.0));
  const StepResult& braked = c.solve(data, reckless);
  EXPECT_EQ(braked.outcome, StepOutcome::kFallback);
  EXPECT_EQ(braked.reason, FallbackReason::kTimeLimit);
}

TEST(CbmpcController, OutOfTimeInStepBrakesWithinTheLimitsAndStopsWhenTheUserLetsGo) {
  // Every solve runs out of time. The walker was moving at 0.5 m/s and the user lets go: it
  // must come to rest along the braking profile (never faster, never a jump the base cannot
  // follow), not replay a plan (the zero warm start would be a 0.5 m/s step to rest).
  CbmpcSettings s;
  s.solver.max_solve_time_s = 1e-9;
  CbmpcController c(s);
  c.recordAppliedCommand(Input(0.5, 0.0, 0.0));
  c.recordAppliedCommand(Input(0.5, 0.0, 0.0));
  StepInput in = forwardPush(0.0);
  const double t = s.ocp.step_s;
  double speed = 0.5;
  double accel = 0.0;
  int at_rest = -1;
  for (int k = 0; k < 30; ++k) {
    in.velocity = c.previousCommand();
    const StepResult& r = c.step(in);
    EXPECT_EQ(r.outcome, StepOutcome::kFallback) << k;
    EXPECT_EQ(r.reason, FallbackReason::kTimeLimit) << k;
    const double a = (r.command.x() - speed) / t;
    EXPECT_LE(r.command.x(), speed + 1e-12) << k;
    EXPECT_GE(a, -s.braking.deceleration.x() - 1e-9) << k;
    if (k > 0) {
      EXPECT_LE(std::abs(a - accel) / t, s.braking.jerk.x() + 1e-6) << k;
    }
    speed = r.command.x();
    accel = a;
    if (at_rest < 0 && speed == 0.0) at_rest = k;
  }
  ASSERT_GE(at_rest, 0) << "never came to rest";
  EXPECT_LE(at_rest * t, 1.0) << "0.5 m/s at 1 m/s^2 with a 4 m/s^3 ramp stops in under 1 s";
}

}  // namespace

namespace {

// A wall on the left, parallel to the walker, 4 cm from its left face: world points every
// 10 cm along y = b + 0.04, x = a + 0.01 + 0.1 i.
PointList wallOnTheLeft() {
  PointList wall;
  for (int i = -30; i <= 60; ++i) wall.emplace_back(0.46 + 0.1 * i, 0.44);
  return wall;
}

// The N_obs points of `world` nearest to the footprint, in the body frame of pose x.
PointList nearestInBodyFrame(const FootprintCbf& cbf, const PointList& world, const State& x,
                             int count) {
  PointList body;
  for (const Point2& p : world) body.push_back(FootprintCbf::bodyFramePoint(x, p));
  std::sort(body.begin(), body.end(), [&](const Point2& l, const Point2& r) {
    return cbf.clearance(l) < cbf.clearance(r);
  });
  body.resize(std::min<std::size_t>(body.size(), static_cast<std::size_t>(count)));
  return body;
}

TEST(CbmpcController, SlidesAlongAWallThatOnlyItsCornerFaces) {
  // The wall point 11 cm beyond the front-left corner, O = (0.56, 0.44), has h_front = 0.11 and
  // h_left = 0.04 (floor 0.01). The paper's row takes the larger face, front:
  // -vx + omega O_y + gamma (h_front - 0.01) >= 0, and h_front shrinks as the walker advances,
  // so it allows vx <= 0.1 m/s now and less later, plus what turning into the wall buys (the
  // corridor freezes of the campaign). The largest-row rule holds the point with the left face
  // (0.04 >= floor + corner_face_margin = 0.03) as soon as the front face would not, and forward
  // motion does not approach that face.
  CbmpcSettings paper = relaxedSettings();
  paper.ocp.row_face = RowFace::kLargestValue;
  paper.ocp.yaw_band = -1.0;  // the paper's problem: free to turn
  CbmpcController frozen(paper);
  const FootprintCbf cbf(paper.footprint);
  StepInput in = forwardPush(30.0);
  in.obstacles = nearestInBodyFrame(cbf, wallOnTheLeft(), State::Zero(), paper.ocp.max_obstacles);
  const StepResult& held = frozen.step(in);
  EXPECT_NE(held.outcome, StepOutcome::kFallback);
  EXPECT_LT(held.command.x(), 0.1);
  EXPECT_GT(held.command.z(), 0.005);  // turning into the wall

  CbmpcController c{relaxedSettings()};
  const double free_speed = CbmpcController{relaxedSettings()}.step(forwardPush(30.0)).command.x();
  const StepResult& r = c.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kSolved);
  EXPECT_GT(r.command.x(), 0.9 * free_speed);
  EXPECT_NEAR(r.command.z(), 0.0, 1e-2);
  EXPECT_LE(r.max_violation, 1e-6);
  // No point of the plan comes closer than the 1 cm margin.
  const double margin = relaxedSettings().ocp.safety_margin;
  EXPECT_GE(r.min_predicted_barrier, margin - 1e-6);
  // Every reported face is one that holds its point, and some are not the largest face.
  const std::size_t points = in.obstacles.size();
  int smaller_faces = 0;
  for (int k = 0; k < 20; ++k) {
    for (std::size_t i = 0; i < points; ++i) {
      const Point2& p = in.obstacles[i];
      const int face = r.active_faces[static_cast<std::size_t>(k) * points + i];
      const double floor = std::min(cbf.barrier(p), margin);
      EXPECT_GE(cbf.row(r.predicted[k], r.plan[k], p, face, 1.0, floor), -1e-6);
      EXPECT_GE(cbf.faceValues(FootprintCbf::bodyFramePoint(r.predicted[k], p))[face],
                floor - 1e-6);
      if (face != cbf.activeFace(FootprintCbf::bodyFramePoint(r.predicted[k], p))) {
        ++smaller_faces;
      }
    }
  }
  EXPECT_GT(smaller_faces, 0);
}

// 3 s of a push on an ideal base (the command is the motion) beside the wall, which lies
// `gap` from the left face; the controller sees the 20 nearest wall points each step.
struct WallRun {
  State end = State::Zero();
  double min_clearance = std::numeric_limits<double>::infinity();
};

WallRun pushAlongTheWall(const CbmpcSettings& s, double gap, const Wrench& wrench) {
  CbmpcController c(s);
  const FootprintCbf cbf(s.footprint);
  PointList world = wallOnTheLeft();
  for (Point2& p : world) p.y() = s.footprint.half_width + gap;
  WallRun run;
  StepInput in;
  in.wrench = wrench;
  for (int k = 0; k < 30; ++k) {
    in.velocity = c.previousCommand();
    in.obstacles = nearestInBodyFrame(cbf, world, run.end, s.ocp.max_obstacles);
    const StepResult& r = c.step(in);
    EXPECT_NE(r.outcome, StepOutcome::kFallback) << r.message;
    run.end = propagate(run.end, r.command, s.ocp.step_s);
    for (const Point2& p : world) {
      run.min_clearance =
          std::min(run.min_clearance, cbf.clearance(FootprintCbf::bodyFramePoint(run.end, p)));
    }
  }
  return run;
}

TEST(CbmpcController, ClosedLoopAlongAWallKeepsTheMarginAndMoves) {
  // Straight ahead, 4 cm from the wall: only the largest-row rule follows the push.
  for (RowFace rule : {RowFace::kLargestValue, RowFace::kLargestRow}) {
    CbmpcSettings s = relaxedSettings();
    s.ocp.row_face = rule;
    if (rule == RowFace::kLargestValue) s.ocp.yaw_band = -1.0;  // the paper's problem
    SCOPED_TRACE(toString(rule));
    const WallRun run = pushAlongTheWall(s, 0.04, Wrench(30.0, 0.0, 0.0));
    EXPECT_GE(run.min_clearance, s.ocp.safety_margin - 1e-3);
    if (rule == RowFace::kLargestRow) {
      EXPECT_GT(run.end.x(), 2.0);  // at the free push's pace (2.6 m)
      EXPECT_LT(std::abs(run.end.z()), 0.01);
    } else {
      // Creeps (0.8 m), turning into the wall (0.06 rad: the reference's yaw starts from the
      // model's, 0 without torque, so the optimiser's own turn is not carried on as the user's).
      EXPECT_LT(run.end.x(), 1.0);
      EXPECT_GT(run.end.z(), 0.04);
    }
  }
}

TEST(CbmpcController, TheCornerMarginGivesThePaperFaceBackCloseToAWall) {
  // 2 cm from the wall the left face separates the wall points by less than floor + margin
  // (0.01 + 0.02): the larger face holds them, as in the paper, and the walker creeps; with a
  // margin of 0 it slides. Both keep the 1 cm margin. (The cost of the margin: a user leaning
  // into a wall gets the paper's behaviour back once within 3 cm of it.)
  CbmpcSettings s = relaxedSettings();
  const WallRun with_margin = pushAlongTheWall(s, 0.02, Wrench(30.0, 0.0, 0.0));
  s.ocp.corner_face_margin = 0.0;
  const WallRun without = pushAlongTheWall(s, 0.02, Wrench(30.0, 0.0, 0.0));
  EXPECT_LT(with_margin.end.x(), 0.5 * without.end.x());  // 1.1 m against 2.6 m
  EXPECT_GT(without.end.x(), 2.0);
  EXPECT_GE(with_margin.min_clearance, s.ocp.safety_margin - 1e-3);
  EXPECT_GE(without.min_clearance, s.ocp.safety_margin - 1e-3);
}

}  // namespace

TEST(CbmpcController, NeverTurnsAgainstTheUsersTorque) {
  // 2 cm from a wall on the left the paper's face holds the wall points beyond the front-left
  // corner (corner_face_margin), and the optimiser, free to yaw, plans to creep forward by
  // turning into the wall: against the user, who turns away from it (tau < 0). That skew froze
  // the walker in gaps 5 cm wider than itself (campaign). With the yaw band every planned yaw
  // rate lies between 0 and the reference's, widened by ocp.yaw_band (1e-5 rad/s).
  const CbmpcSettings s = relaxedSettings();
  const FootprintCbf cbf(s.footprint);
  PointList world = wallOnTheLeft();
  for (Point2& p : world) p.y() = s.footprint.half_width + 0.02;
  StepInput in;
  in.wrench = Wrench(30.0, 0.0, -0.5);
  in.velocity = Input(0.1, 0.0, 0.0);
  in.obstacles = nearestInBodyFrame(cbf, world, State::Zero(), s.ocp.max_obstacles);
  const auto largest_yaw = [](const StepResult& r) {
    double most = -std::numeric_limits<double>::infinity();
    for (const Input& u : r.plan) most = std::max(most, u.z());
    return most;
  };

  CbmpcSettings free_yaw = s;
  free_yaw.ocp.yaw_band = -1.0;
  CbmpcController unbounded(free_yaw);
  const StepResult& against = unbounded.step(in);
  ASSERT_NE(against.outcome, StepOutcome::kFallback) << against.message;
  EXPECT_GT(largest_yaw(against), 0.01);  // the mechanism: a left turn the user did not ask for

  CbmpcController c(s);
  const StepResult& r = c.step(in);
  ASSERT_NE(r.outcome, StepOutcome::kFallback) << r.message;
  InputSequence velocities;
  StateTrajectory poses;
  admittanceReference(s.admittance, in.wrench, in.velocity, s.ocp.step_s, s.ocp.horizon_steps,
                      poses, &velocities);
  for (int k = 0; k < s.ocp.horizon_steps; ++k) {
    const double reference = velocities[static_cast<std::size_t>(k)].z();
    ASSERT_LT(reference, 0.0);
    EXPECT_LE(r.plan[k].z(), s.ocp.yaw_band + 1e-7) << "step " << k;
    EXPECT_GE(r.plan[k].z(), reference - s.ocp.yaw_band - 1e-7) << "step " << k;
  }
  EXPECT_LE(r.max_violation, 1e-6);
  EXPECT_GE(r.min_predicted_barrier, s.ocp.safety_margin - 1e-6);
}

namespace {

// Closed loop in yaw only: the user turns the walker with `torque` for `steps` periods, the
// base turns as measured_of(command) says; returns the commands' yaw rates.
std::vector<double> turnFor(CbmpcController& c, double torque, const PointList& points, int steps,
                            double (*measured_of)(double)) {
  std::vector<double> yaw;
  StepInput in;
  in.wrench = Wrench(0.0, 0.0, torque);
  in.obstacles = points;
  for (int k = 0; k < steps; ++k) {
    in.velocity = Input(0.0, 0.0, measured_of(c.previousCommand().z()));
    const StepResult& r = c.step(in);
    EXPECT_NE(r.outcome, StepOutcome::kFallback) << "step " << k << ": " << r.message;
    yaw.push_back(r.command.z());
  }
  return yaw;
}

double turnsAsCommanded(double command) { return command; }
double heldByHand(double) { return 0.0; }

}  // namespace

TEST(CbmpcController, TheYawReferenceDoesNotWindUpWhileATurnIsHeld) {
  // A point 5 mm ahead of the front face near its right end and one 5 mm behind the back face
  // near its left end: a left turn swings the first end forward and the second backward, so
  // at their floors (min(h, margin) = h) a left turn needs the walker to back up and to advance
  // at once: it is held. The user holds 2 N m for 3 s. Were the reference's yaw started from the model's own state, it
  // would have wound up to tau / D (1 - e^-3) = 0.095 rad/s and the walker would lurch by that
  // much when released; started from the measured yaw rate (0), the first free command is the
  // model's first step from rest, T tau / M = 0.01 rad/s.
  const CbmpcSettings s = relaxedSettings();
  const double torque = 2.0;
  const PointList held = {Point2(s.footprint.half_length + 0.005, -s.footprint.half_width + 0.05),
                          Point2(-s.footprint.half_length - 0.005, s.footprint.half_width - 0.05)};
  CbmpcController c(s);
  const std::vector<double> while_held = turnFor(c, torque, held, 30, turnsAsCommanded);
  for (double w : while_held) EXPECT_LE(w, s.ocp.yaw_band + 1e-6);
  const std::vector<double> released = turnFor(c, torque, {}, 1, turnsAsCommanded);
  const double two_steps =
      admittanceVelocity(s.admittance, Wrench(0, 0, torque), Input::Zero(), s.ocp.step_s, 2).z();
  EXPECT_LE(released[0], 1.05 * two_steps);
  EXPECT_GT(released[0], 0.0);
}

TEST(CbmpcController, TheYawReferenceFollowsTheModelOnlyWhileTheBaseTurnsAsCommanded) {
  // Free space, 2 N m. A base that turns as commanded gets the model's yaw rate: after 3 s
  // tau / D (1 - e^-3) = 0.095 rad/s. A base held by hand (measured 0) keeps the reference at
  // the measured start: the command stays near the model's first step (0.01 rad/s) instead of
  // winding up.
  const CbmpcSettings s = relaxedSettings();
  const double torque = 2.0;
  const double model_3s =
      admittanceVelocity(s.admittance, Wrench(0, 0, torque), Input::Zero(), s.ocp.step_s, 30).z();
  CbmpcController free_base(s);
  EXPECT_NEAR(turnFor(free_base, torque, {}, 30, turnsAsCommanded).back(), model_3s,
              1e-3 * model_3s);
  CbmpcController held_base(s);
  const std::vector<double> held = turnFor(held_base, torque, {}, 30, heldByHand);
  for (double w : held) EXPECT_LE(w, 0.025);
}

TEST(CbmpcController, TheYawReferenceStartsNoFasterThanTheWalkerCanTurn) {
  // 40 N m for 3 s asks tau / D (1 - e^-3) = 1.9 rad/s; the walker turns at most 1.5. When the
  // user lets go, the model's rate decays; started above the limit, the reference would keep
  // the walker at 1.5 rad/s for about ln(1.9 / 1.5) M / D = 0.24 s longer. Clamped, the first
  // command after letting go is already below the limit by the model's first decay step.
  const CbmpcSettings s = relaxedSettings();
  const double limit = s.ocp.input_limit.z();
  CbmpcController c(s);
  const std::vector<double> pushed = turnFor(c, 40.0, {}, 30, turnsAsCommanded);
  EXPECT_NEAR(pushed.back(), limit, 1e-6);
  const std::vector<double> released = turnFor(c, 0.0, {}, 1, turnsAsCommanded);
  const double decayed =
      admittanceVelocity(s.admittance, Wrench::Zero(), Input(0, 0, limit), s.ocp.step_s, 1).z();
  EXPECT_LE(released[0], decayed + 1e-3);
}
