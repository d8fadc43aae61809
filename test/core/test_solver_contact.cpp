// The SLSQP working-set solver where the walker is pressed against things. Each recorded
// instance is a step that failed, used slack or never settled in cbmpc_bench_contact before
// the mechanism named in its test was fixed (the records hold the controller's data and warm
// start bit for bit, core/ocp_record.h); the settings are the defaults (Table II) with a 2 s
// budget, so that no time limit interferes. Reverting the named fix makes its test fail.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/ocp_record.h"
#include "iwander_cbmpc/core/ocp_solver.h"

namespace iwander_cbmpc {
namespace {

CbmpcSettings contactSettings() {
  CbmpcSettings s;
  s.solver.max_solve_time_s = 2.0;
  return s;
}

OcpRecord loadRecord(const std::string& name) {
  const std::string path = std::string(IWANDER_TEST_DATA_DIR) + "/ocp_records/" + name;
  std::ifstream in(path);
  OcpRecord record;
  std::string error;
  EXPECT_TRUE(in.good()) << path;
  EXPECT_TRUE(readOcpRecord(in, record, error)) << path << ": " << error;
  return record;
}

struct Solved {
  OcpSolution solution;
  double max_slack = 0.0;
};

Solved solveRecord(const std::string& name) {
  const CbmpcSettings s = contactSettings();
  const OcpRecord record = loadRecord(name);
  const OcpModel model(s.ocp, s.footprint);
  const auto solver = makeSlsqpSolver(model, s.solver, s.ocp.max_obstacles);
  Solved out;
  solver->solve(record.data, record.warm, out.solution);
  for (double v : out.solution.slack) out.max_slack = std::max(out.max_slack, v);
  return out;
}

// Converged, no slack, exactly feasible, within a few SLSQP runs.
void expectCleanSolve(const Solved& r, int max_runs) {
  EXPECT_EQ(r.solution.status, SolveStatus::kConverged) << r.solution.message;
  EXPECT_FALSE(r.solution.used_slack);
  EXPECT_FALSE(r.solution.anchor_plan);
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_LE(r.solution.max_violation, 1e-6);
  EXPECT_LE(r.solution.inner_solves, max_runs);
}

// Mechanism: SLSQP sees each row as r >= backoff. A point already within the safety margin has
// its floor at h_0, so at step 0 (where the state is fixed) its row is dh/dt alone and the
// backoff demands moving away from it. Two such points on opposite faces (a walker between two
// walls) demand it in opposite directions: the inner problem was infeasible and SLSQP ended
// outside it, also from u = 0. Fix: the backoff of a point's rows is at most half its room at
// rest, gamma (h_0 - h_floor) / 2 (setPointBackoffs).
TEST(SolverContact, WalkerBetweenTwoWallsWithinTheMarginSolvesWithoutSlack) {
  CbmpcSettings s = contactSettings();
  CbmpcController controller(s);
  StepInput in;
  in.wrench = Wrench(30.0, 4.0, 1.0);
  // Both side faces (half-width 0.40 m) 5 mm from a wall: inside the 1 cm safety margin.
  for (double x = -0.40; x <= 0.40 + 1e-9; x += 0.10) {
    in.obstacles.emplace_back(x, 0.405);
    in.obstacles.emplace_back(x, -0.405);
  }
  const StepResult& r = controller.step(in);
  EXPECT_EQ(r.outcome, StepOutcome::kSolved) << r.message;
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_GT(r.command.x(), 0.05) << "the walker may still move along the walls";
  EXPECT_NEAR(r.command.y(), 0.0, 1e-6) << "but not toward either";
}

TEST(SolverContact, RecordedGapBetweenWallsWithinTheMargin) {
  expectCleanSolve(solveRecord("gap_between_walls_within_margin.ocp"), 4);
}

// Mechanism: when SLSQP ended outside its rows, the solver restarted from u = 0 with every row
// re-faced at rest, which is feasible by construction; but it re-faced the cells without
// rebuilding the rows handed to SLSQP, which kept the faces read at the infeasible iterate, so
// u = 0 was not feasible for them and the restart failed too ("ended outside its own
// constraints, also from u = 0"). Fix: restartAtRest() rebuilds the rows at rest.
TEST(SolverContact, RestartAtRestRebuildsTheRows) {
  expectCleanSolve(solveRecord("clutter_restart_at_rest.ocp"), 6);
}

// Mechanism: a point re-faced at step k (it moves around a corner of the footprint along the
// plan) showed the same change at step k + 1 after the next SLSQP run, and so on: one run per
// step, and the working set never settled within max_outer_iterations. Fix: the later steps
// whose cells still had the old face take the new one at once (propagateRefacing).
TEST(SolverContact, AFaceChangePropagatesAlongTheHorizon) {
  expectCleanSolve(solveRecord("corner_face_wave.ocp"), 4);
}

// Mechanism: a cell flipping back to a face it had kept both faces (bounded cycling), also a
// face the point lies behind at rest; its row then demands moving away from the point at once,
// which with the wall's other points made the inner problem infeasible (slack after 63 runs).
// Fix: a cell keeps both faces only where both separate the point at rest (keepBothFaces).
TEST(SolverContact, BothFacesOnlyWhereBothSeparateThePointAtRest) {
  expectCleanSolve(solveRecord("wall_corner_point_both_faces.ocp"), 4);
}

// Mechanism: wedged in a gap, two nearly opposite rows at step 0 (a left-face and a right-face
// point at the front corners) carry KKT multipliers of 1.3e4 each, above rho_1 = 1e4, so the
// paper's penalised problem prefers a slack of 1e-6 and the solver used it, relaxing a barrier
// that the hard problem keeps. Fix: the slack formulation is solved only when the hard problem
// gives no exactly feasible plan.
TEST(SolverContact, NoSlackInAWedgeWhereTheMultipliersExceedRho1) {
  expectCleanSolve(solveRecord("gap_wedge_large_multipliers.ocp"), 4);
}

// A point at a front corner of the footprint, within the margin, whose largest face flips
// between front and side with a millimetre of sideways motion (recorded with the paper's
// largest face as the only one trusted beyond the corner). The plan SLSQP finds at rest slides
// a millimetre sideways and back, which makes the side face the largest for most of the
// horizon, and with the side face SLSQP cannot meet its rows from that plan; the restart at
// rest brings the front face back. Two mechanisms keep this from becoming a stall: the face
// that separates the point at the start may hold it while it separates it by the floor
// (FootprintCbf::rowFace), so plans that keep the point in front of the front face are
// exactly feasible and one of them is kept as the anchor; and the solver stops at the second
// restart instead of repeating the round (and then solving the slack problem, which traded a
// barrier for cost at up to 0.1 m/s). The caller applies the anchor: a feasible plan, no brake.
TEST(SolverContact, ACornerPointCyclingBetweenFacesEndsFastOnAFeasiblePlan) {
  const Solved r = solveRecord("wall_corner_point_cycle.ocp");
  EXPECT_EQ(r.solution.status, SolveStatus::kOuterLimit);
  EXPECT_NE(r.solution.message.find("cycles"), std::string::npos) << r.solution.message;
  EXPECT_TRUE(r.solution.anchor_plan) << "no exactly feasible plan to apply: the walker brakes";
  EXPECT_LE(r.solution.max_violation, 1e-6);
  EXPECT_FALSE(r.solution.used_slack);
  EXPECT_EQ(r.max_slack, 0.0);
  EXPECT_LE(r.solution.inner_solves, 10);
}

// Mechanism: SLSQP stops with "inequality constraints incompatible" (NLOPT_FAILURE) when the
// linearisation at an iterate has no feasible step, here after the restart at rest in a
// cluttered room: a statement about one linearisation, not about the problem, yet the solver
// braked on the status alone. Fix: FAILURE ends the run like ROUNDOFF_LIMITED, and the point it
// stopped at is checked against the rows like any other end point (runInner).
TEST(SolverContact, IncompatibleLinearisationEndsTheRunNotTheSolve) {
  expectCleanSolve(solveRecord("clutter_slsqp_incompatible.ocp"), 3);
}

// Mechanism: in a corridor gap 16 cm wider than the walker, skewed by 0.09 rad, the wall 3.8 cm
// from the front-right corner and a box 4.5 cm from the rear-left one lie within the corner
// LiDARs' range_min: their beams read "too close" and the fusion places each such obstacle 1 mm
// from the sensor along its beam (the near ends, perception/scan_fusion.h). A near end beyond
// the corner was held by the larger face (its floor was that face's value, the smaller face
// fell short of it and of the corner margin), and the front face forbids moving on: the walker
// froze for 80 s while the user pushed 29 N forward (campaign). Fix: a too-close near end
// within the corner margin of a corner, on a beam at least ocp.near_end_beam_angle from both
// faces' lines, takes the smaller face value as its floor and may be held by either face
// (eitherFaceHolds, FootprintCbf::barrierFloor, rowFace), and the search starts each such
// cell on the face whose row is larger under the admittance reference's input (SlsqpOcpSolver
// searchFace): at rest the larger face's row is larger, and the plan stayed at 0.3 mm/s. The
// record's obstacles and too-close flags are the fused points of that state (the walker at
// rest); the controller computes the floors itself.
TEST(SolverContact, NearEndsAtACornerInAGapDoNotHoldTheWalker) {
  const CbmpcSettings s = contactSettings();
  const OcpRecord record = loadRecord("corridor_gap_near_ends.ocp");
  CbmpcController controller(s);
  StepInput in;
  in.wrench = Wrench(29.0, 2.8, 0.75);  // the user's push in that state
  in.obstacles = record.data.obstacles;
  in.point_kinds = record.data.point_kinds;
  const FootprintCbf cbf(s.footprint);
  int near_corner = 0;
  for (std::size_t i = 0; i < in.obstacles.size(); ++i) {
    near_corner += eitherFaceHolds(cbf, in.obstacles[i], s.ocp, record.data.kindOf(i));
  }
  EXPECT_GE(near_corner, 2) << "the record should hold near ends that either face may hold";
  double command = 0.0;
  for (int step = 0; step < 5; ++step) {
    const StepResult& r = controller.step(in);
    ASSERT_EQ(r.outcome, StepOutcome::kSolved) << r.message;
    EXPECT_LE(r.max_violation, 1e-6);
    command = r.command.x();
  }
  // The walker at rest may move on along the wall (the reference asks for 0.14 m/s at once).
  EXPECT_GE(command, 0.02);
}

// The slack formulation remains the answer where the hard problem may have no solution: points
// inside the footprint with floor 0 (the benchmark's problem) violate their rows even at rest,
// and one inside the front face and one inside the back face ask to move away from both.
TEST(SolverContact, TheSlackIsUsedWhereNotEvenRestKeepsTheRows) {
  const CbmpcSettings s = contactSettings();
  const OcpModel model(s.ocp, s.footprint);
  const auto solver = makeSlsqpSolver(model, s.solver, s.ocp.max_obstacles);
  OcpData data;
  data.reference.assign(static_cast<std::size_t>(s.ocp.horizon_steps) + 1, State::Zero());
  data.obstacles.emplace_back(0.40, 0.0);   // 5 cm inside the front face
  data.obstacles.emplace_back(-0.40, 0.0);  // 5 cm inside the back face
  OcpSolution solution;
  solver->solve(data, InputSequence(static_cast<std::size_t>(s.ocp.horizon_steps), Input::Zero()),
                solution);
  EXPECT_EQ(solution.status, SolveStatus::kConverged) << solution.message;
  EXPECT_TRUE(solution.used_slack);
  double max_slack = 0.0;
  for (double v : solution.slack) max_slack = std::max(max_slack, v);
  EXPECT_GT(max_slack, 1e-3);
  EXPECT_LE(solution.max_violation, 1e-6);  // every row holds with its slack
}

}  // namespace
}  // namespace iwander_cbmpc
