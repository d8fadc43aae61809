// Working-set SLSQP solver of the CB-MPC OCP.
//
// Plain single-shooting SLSQP on this problem stalls far from the optimum and cycles when the
// argmax face of a point switches between iterates. Each step below fixes one of those; the
// ones that stand alone are their own units in core/solver/ (named in brackets), each with its
// own tests:
//
// 1. Preconditioning. Per input channel d the inputs are u_d = G_d y_d with G_d = L_d^{-T} and
//    L_d L_d^T = the constant part of the Hessian (effort + jerk + Gauss-Newton tracking at
//    theta = 0). SLSQP starts its BFGS from the identity, which is then nearly exact.
//    [input_preconditioner.h]
// 2. Checked working set. Only CBF rows close to binding at the warm start enter the first
//    SLSQP run. After every run all N x N_obs rows are evaluated under the exact definition
//    (face = the one OcpData::row_face names at the predicted state and plan); violated rows
//    join and SLSQP runs again. [face_cells.h: the working set's grid of (step, point) cells]
// 3. Frozen faces. Inside one run each working row keeps its face, so the inner problem is
//    smooth. A row whose exact face changed is re-faced only if it matters (it was binding or
//    is now violated), and the same point's later steps that still had the old face take the
//    new one at once (a point moving round a corner along the plan would otherwise be
//    re-faced one step per run). A row that flips back to a face it had keeps both faces,
//    where both separate the point at rest, which bounds the cycling. [face_cells.h: carrying a
//    re-facing to the later steps]
// 4. Input bounds enter the working set only when an input comes near its limit.
// 5. No slack while the hard problem has a solution: u = 0 always is feasible (every row
//    reduces to gamma (h_0 - h_floor) >= 0, and each point's backoff is kept below that), so
//    the inner problem drops the N slacks, and the slack formulation is solved only when no
//    exactly feasible hard plan was found at all. The slack relaxes a barrier; the paper's
//    penalised optimum uses it wherever the summed CBF multipliers of a step exceed rho_1,
//    which a walker wedged between two nearly opposite rows reaches (1.3e4 against 1e4),
//    although the hard problem is feasible there.
// 6. With frozen faces a row is affine in the obstacle point, so among points sharing a face at
//    a step only the vertices of their convex hull can bind, and of those only the ones that are
//    extreme for headings near the iterate's; only those enter SLSQP. [hull_pruning.h]
// 7. Face prediction. Most extra working-set rounds come from a binding row whose argmax face
//    changes between the warm start and the solution: each such change costs a full SLSQP run
//    that restarts its BFGS. Before the first run, one or two QP steps in the preconditioned
//    variables (where the cost Hessian is close to the identity) predict the solution; the
//    faces read there, and the rows violated there, start the working set, and SLSQP starts
//    from the prediction. [hildreth_qp.h: the predictor's QP]
// 8. Search face. A too-close near end beside a corner may take either face; its cells start on
//    the one the admittance reference's motion needs (searchFace), not the one rest prefers.
// The exact check of step 2 is the guarantee; steps 3 to 8 only decide what SLSQP sees.
#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "iwander_cbmpc/core/ocp_solver.h"
#include "iwander_cbmpc/core/solver/face_cells.h"
#include "iwander_cbmpc/core/solver/hildreth_qp.h"
#include "iwander_cbmpc/core/solver/hull_pruning.h"
#include "iwander_cbmpc/core/solver/input_preconditioner.h"

namespace iwander_cbmpc {

const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kOuterLimit: return "working set did not settle";
    case SolveStatus::kTimeLimit: return "time limit";
    case SolveStatus::kNumericalFailure: return "numerical failure";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

struct CbfRow {
  int k;
  int point;
  int face;
};

// The face predictor: at most this many QP steps, fewer when a step changes no face. From a
// cold start (u = 0) the faces keep changing for 3-4 steps: with 2 steps n20 --cold has p99
// 17 ms, with 4 12 ms (docs/benchmarks.md); a warm start settles in 1-2.
constexpr int kPredictionSteps = 4;
// Dual coordinate-ascent sweeps per predictor QP; the QP only steers, it need not be exact.
constexpr int kPredictionSweeps = 50;
// Half-width [rad] of the heading window in which a hull vertex must be extreme to enter SLSQP.
// Rows are built at the predicted plan, which is close to the solution; a vertex that becomes
// binding outside the window is found by the exact check and then always enters (FaceCells::forced).
constexpr double kVertexHeadingWindow = 0.05;

// SLSQP also stops when the cost changes by less than this between iterations. With the
// reference-deviation terms a plan that follows the admittance model exactly costs 0, so in free
// space the relative test |dJ| < relative_cost_tolerance |J| cannot fire as J -> 0 and SLSQP
// ran to 20-30 evaluations (3.7 ms) on a plan already within 1e-6 m/s of u_ref; with this
// test, 6 (1.4 ms), the same command. 1e-12 is an R-weighted deviation of
// sqrt(1e-12 / (N R)) = 4.5e-8 m/s held over the whole horizon (N = 20, R = 25): nothing a base
// resolves, and far below every n20 benchmark cost's relative tolerance (costs > 0.02, so
// 5e-8 J > 1e-9). At 1e-9 the free-space step took 5 evaluations, but SLSQP's earlier stops
// near walls changed the working set's path enough that one campaign solve in about 10^5
// cycled between faces and braked.
constexpr double kAbsoluteCostTolerance = 1e-12;

struct BoundRow {
  int k;
  int channel;
  double sign;  // +1: u <= upper, -1: -u <= -lower (OcpModel::inputBounds)
};

class SlsqpOcpSolver final : public OcpSolver {
 public:
  SlsqpOcpSolver(const OcpModel& model, const SolverSettings& settings, int max_obstacles)
      : model_(model),
        settings_(settings),
        n_(model.horizon()),
        max_points_(max_obstacles),
        preconditioner_(model.settings(), model.horizon(), model.step()),
        cells_(model.horizon(), max_obstacles) {
    opt_hard_ = nlopt_create(NLOPT_LD_SLSQP, 3 * n_);
    opt_slack_ = nlopt_create(NLOPT_LD_SLSQP, 4 * n_);
    for (nlopt_opt opt : {opt_hard_, opt_slack_}) {
      nlopt_set_min_objective(opt, &SlsqpOcpSolver::objective, this);
      nlopt_set_ftol_rel(opt, settings_.relative_cost_tolerance);
      nlopt_set_ftol_abs(opt, kAbsoluteCostTolerance);
      nlopt_set_maxeval(opt, settings_.max_inner_iterations);
    }
    const std::size_t cells = static_cast<std::size_t>(n_) * max_points_;
    cell_value_.assign(cells, 0.0);
    cell_face_.assign(cells, 0);
    point_violated_.assign(max_points_, 0);
    point_backoff_.assign(max_points_, 0.0);
    stale_cells_.reserve(cells);
    inputs_.resize(n_);
    anchor_.resize(n_);
    grad_u_.resize(n_);
    row_grad_.resize(n_);
    slack_.assign(n_, 0.0);
    x_.assign(4 * n_, 0.0);
    last_x_.assign(4 * n_, std::numeric_limits<double>::quiet_NaN());
    const std::size_t max_rows = cells * kFaceCount + 6 * static_cast<std::size_t>(n_);
    tolerances_.assign(max_rows, settings_.inner_constraint_tolerance);
    // Every buffer at its largest size now, so that a solve makes no allocation of its own.
    zero_inputs_.assign(n_, Input::Zero());
    model_.computeRollout(zero_inputs_, rollout_);
    model_.computeRollout(zero_inputs_, anchor_rollout_);
    model_.computeRollout(zero_inputs_, zero_rollout_);
    grad_s_.assign(n_, 0.0);
    values_.reserve(max_rows);
    x_grad_.assign(4 * n_, 0.0);
    row_gradient_y_.assign(4 * n_, 0.0);
    bounds_scratch_.assign(4 * n_, -HUGE_VAL);
    qp_rows_.resize(3 * n_, static_cast<Eigen::Index>(max_rows));
    multipliers_.resize(static_cast<Eigen::Index>(max_rows));
    row_norms_.resize(static_cast<Eigen::Index>(max_rows));
    predicted_step_.resize(3 * n_);
    cbf_rows_.reserve(cells * kFaceCount);
    bound_rows_.reserve(6 * static_cast<std::size_t>(n_));
    group_.reserve(max_points_);
    hull_.reserve(2 * static_cast<std::size_t>(max_points_));
    kept_.reserve(2 * static_cast<std::size_t>(max_points_));
  }

  ~SlsqpOcpSolver() override {
    nlopt_destroy(opt_hard_);
    nlopt_destroy(opt_slack_);
  }

  SlsqpOcpSolver(const SlsqpOcpSolver&) = delete;
  SlsqpOcpSolver& operator=(const SlsqpOcpSolver&) = delete;

  void setDeadline(Clock::time_point deadline) override { deadline_ = deadline; }

  void solve(const OcpData& data, const InputSequence& warm, OcpSolution& sol) override {
    start_ = Clock::now();
    stop_at_ = deadline_;
    if (std::isfinite(settings_.max_solve_time_s) &&
        settings_.max_solve_time_s < std::chrono::duration<double>(deadline_ - start_).count()) {
      stop_at_ = start_ + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(settings_.max_solve_time_s));
    }
    data_ = &data;
    sol.status = SolveStatus::kNumericalFailure;
    sol.message.clear();
    sol.used_slack = false;
    sol.anchor_plan = false;
    sol.evaluations = 0;
    sol.inner_solves = 0;
    sol.max_working_rows = 0;
    evaluations_ = 0;

    const int points = static_cast<int>(data.obstacles.size());
    if (points > max_points_ || static_cast<int>(warm.size()) != n_ ||
        static_cast<int>(data.reference.size()) != n_ + 1) {
      sol.message = "OCP data does not match the solver's dimensions";
      finish(sol, zero_inputs_);
      return;
    }

    // Warm start, clipped into the input box (SLSQP may start infeasible, but not outside the
    // region where the bounds were left out of the working set).
    for (int k = 0; k < n_; ++k) {
      inputs_[k] = clipToBounds(k, warm[k]);
      if (!inputs_[k].allFinite()) inputs_[k].setZero();
    }
    std::fill(slack_.begin(), slack_.end(), 0.0);
    setPointBackoffs(points);
    initialiseWorkingSet(points);
    anchor_ = inputs_;
    model_.computeRollout(anchor_, anchor_rollout_);
    anchor_is_plan_ = model_.maxViolation(data, anchor_, slack_, anchor_rollout_) <=
                      settings_.feasibility_tolerance;
    if (!anchor_is_plan_) {
      for (auto& u : anchor_) u.setZero();
      model_.computeRollout(anchor_, anchor_rollout_);
    }

    for (int step = 0; step < kPredictionSteps; ++step) {
      if (!predictFaces(points)) break;
    }
    bool settled = runWorkingSetLoop(sol, /*with_slack=*/false);
    if (!settled && sol.status != SolveStatus::kTimeLimit && !timeUp()) {
      // One retry of the hard problem from u = 0, every row on its face at rest: feasible by
      // construction (restartAtRest).
      restartAtRest(points);
      settled = runWorkingSetLoop(sol, /*with_slack=*/false);
    }
    sol.anchor_plan = false;
    if (!settled && anchor_is_plan_ && (sol.status == SolveStatus::kOuterLimit ||
                                        sol.status == SolveStatus::kTimeLimit)) {
      // Out of iterations or time: the last plan that passed the exact check (a solved iterate,
      // or the shifted previous plan) is smooth and safe; better than braking blindly. (After
      // a numerical failure the solver brakes: that warm start may be the zeros of a dropped
      // one, an instant stop.)
      inputs_ = anchor_;
      std::fill(slack_.begin(), slack_.end(), 0.0);
      sol.anchor_plan = true;
      sol.message += "; last exactly feasible plan returned";
    } else if (!settled && !anchor_is_plan_ && !restIsFeasible() && !timeUp()) {
      // Not even u = 0 keeps every row (a point inside the footprint with floor 0, as in the
      // benchmark): the hard problem may have no solution, and the slack-relaxed problem of
      // the paper is the one formulation that is feasible whatever the rows say. Where u = 0
      // is feasible the slack would only trade a barrier for cost: the solve fails and the
      // caller brakes.
      restartAtRest(points);
      sol.used_slack = true;
      settled = runWorkingSetLoop(sol, /*with_slack=*/true);
    }
    if (settled) {
      sol.status = SolveStatus::kConverged;
      sol.message.clear();
    }
    finish(sol, inputs_);
  }

 private:
  // ---- variables (InputPreconditioner) ----------------------------------------------------
  void encode(const InputSequence& u, const std::vector<double>& s, double* x) const {
    preconditioner_.encode(u, s, x);
  }

  // Decodes x into inputs_/slack_ and recomputes the rollout unless x is the last one seen
  // (SLSQP evaluates the objective and the constraints at the same point).
  void decode(unsigned nx, const double* x) {
    if (std::memcmp(x, last_x_.data(), nx * sizeof(double)) == 0 && nx == last_nx_) return;
    std::memcpy(last_x_.data(), x, nx * sizeof(double));
    last_nx_ = nx;
    preconditioner_.decodeInputs(x, inputs_);
    const bool with_slack = nx == static_cast<unsigned>(4 * n_);
    const double scale = preconditioner_.slackScale();
    for (int k = 0; k < n_; ++k) slack_[k] = with_slack ? x[3 * n_ + k] / scale : 0.0;
    model_.computeRollout(inputs_, rollout_);
  }

  void toVariableGradient(const InputSequence& grad_u, int k_max, double sign, double* out) const {
    preconditioner_.toVariableGradient(grad_u, k_max, sign, out);
  }

  // ---- NLopt callbacks --------------------------------------------------------------------
  static double objective(unsigned nx, const double* x, double* grad, void* self_ptr) {
    auto* self = static_cast<SlsqpOcpSolver*>(self_ptr);
    ++self->evaluations_;
    self->stopIfLate();
    self->decode(nx, x);
    const bool with_slack = nx == static_cast<unsigned>(4 * self->n_);
    const double j = self->model_.cost(*self->data_, self->inputs_, self->slack_, self->rollout_,
                                       grad ? &self->grad_u_ : nullptr,
                                       grad ? &self->grad_s_ : nullptr);
    if (grad) {
      self->toVariableGradient(self->grad_u_, self->n_ - 1, 1.0, grad);
      if (with_slack) {
        for (int k = 0; k < self->n_; ++k) {
          grad[3 * self->n_ + k] = self->grad_s_[k] / self->preconditioner_.slackScale();
        }
      }
    }
    return j;
  }

  // NLopt's convention is c(x) <= 0, so each row r >= 0 is returned as -r.
  static void constraints(unsigned m, double* result, unsigned nx, const double* x, double* grad,
                          void* self_ptr) {
    auto* self = static_cast<SlsqpOcpSolver*>(self_ptr);
    self->stopIfLate();
    self->decode(nx, x);
    const int n = self->n_;
    const bool with_slack = nx == static_cast<unsigned>(4 * n);
    const OcpData& data = *self->data_;
    unsigned i = 0;
    for (const CbfRow& row : self->cbf_rows_) {
      const Point2& p = data.obstacles[row.point];
      const double floor = data.floorOf(row.point);
      result[i] = self->point_backoff_[row.point] -
                  (self->model_.row(self->rollout_, self->inputs_, row.k, p, row.face, floor) +
                   self->slack_[row.k]);
      if (grad) {
        double* g = grad + static_cast<std::size_t>(i) * nx;
        self->model_.rowGradient(self->rollout_, self->inputs_, row.k, p, row.face, floor,
                                 self->row_grad_);
        self->toVariableGradient(self->row_grad_, row.k, -1.0, g);
        if (with_slack) {
          std::fill(g + 3 * n, g + 4 * n, 0.0);
          g[3 * n + row.k] = -1.0 / self->preconditioner_.slackScale();
        }
      }
      ++i;
    }
    for (const BoundRow& b : self->bound_rows_) {
      result[i] = b.sign * self->inputs_[b.k][b.channel] - self->boundOf(b);
      if (grad) {
        double* g = grad + static_cast<std::size_t>(i) * nx;
        std::fill(g, g + nx, 0.0);
        for (int j = b.k; j < n; ++j) {
          g[b.channel * n + j] = b.sign * self->preconditioner_.inputSensitivity(b.channel, b.k, j);
        }
      }
      ++i;
    }
    (void)m;
  }

  // ---- working set ------------------------------------------------------------------------
  // The face the exact problem imposes on point i at step k of plan u (OcpData::row_face).
  int rowFace(const Rollout& r, const InputSequence& u, int k, int i) const {
    return model_.rowFace(*data_, r, u, k, static_cast<std::size_t>(i));
  }

  // The face cell (k, i) starts the search with, where `face` is the one at the warm start. A
  // point either face of its corner may hold (eitherFaceHolds) is separated by both faces of the
  // corner at the start (FootprintCbf::barrierFloor), and it is kept if either face's row
  // holds. At the warm start, often u = 0, the larger face has the larger row, and its row
  // forbids moving on past the point (a corner sliding along a wall), so the search would stay
  // there. The face that lets the plan go where the cost asks is the one whose row is larger
  // under the admittance reference's input at that step, from x_0.
  int searchFace(int k, int i, int face) const {
    if (data_->row_face != RowFace::kLargestRow || data_->reference_inputs.empty()) return face;
    const Point2& p = data_->obstacles[i];
    const auto index = static_cast<std::size_t>(i);
    if (!eitherFaceHolds(model_.cbf(), p, model_.settings(), data_->kindOf(index))) return face;
    return model_.cbf().rowFace(State::Zero(), data_->reference_inputs[k], p,
                                model_.settings().cbf_rate, data_->floorOf(index),
                                data_->row_face, model_.settings().corner_face_margin, true);
  }

  std::size_t cell(int k, int point) const { return cells_.index(k, point); }

  void initialiseWorkingSet(int points) {
    cells_.clear();
    bound_rows_.clear();
    model_.computeRollout(inputs_, rollout_);
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < points; ++i) {
        const Point2& p = data_->obstacles[i];
        const int face = searchFace(k, i, rowFace(rollout_, inputs_, k, i));
        const double r = model_.row(rollout_, inputs_, k, p, face, data_->floorOf(i));
        if (r < settings_.working_set_margin) {
          cells_.mask(cell(k, i)) = static_cast<std::uint8_t>(1u << face);
          cells_.history(cell(k, i)) = cells_.mask(cell(k, i));
        }
      }
      addNearBounds(k);
    }
  }

  // SLSQP sees row (k, i) as r >= b_i. At u = 0 a row of point i on face j is
  // gamma (h_j(x_0) - h_floor), so b_i = min(backoff, gamma (h_min - h_floor) / 2), h_min the
  // smallest face value that still reaches the floor (the faces a row may take), keeps u = 0
  // strictly inside every row SLSQP sees. A point already within the safety margin has
  // h_floor = h_0 and b_i = 0 (so has a point beside a corner, whose floor is its smaller face
  // value): with the full backoff its step-0 row would demand moving away from it
  // (dh/dt >= backoff), and two such points on opposite faces (a walker between two walls)
  // make that demand, and the whole inner problem, infeasible.
  void setPointBackoffs(int points) {
    const double gamma = model_.settings().cbf_rate;
    for (int i = 0; i < points; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const double floor = data_->floorOf(index);
      const auto h = model_.cbf().faceValues(data_->obstacles[index]);
      double h_min = *std::max_element(h.begin(), h.end());
      for (double hj : h) {
        if (hj >= floor) h_min = std::min(h_min, hj);
      }
      const double room = 0.5 * gamma * (h_min - floor);
      point_backoff_[i] = std::max(0.0, std::min(settings_.constraint_backoff, room));
    }
  }

  // A cell flipping back to a face it had keeps both faces (bounds the cycling), but only the
  // faces that separate the point from the footprint at rest (h_j(x_0) >= h_floor): a row on a
  // face the point lies behind demands moving away from it now, and two such demands on
  // opposite sides make the inner problem infeasible.
  std::uint8_t keepBothFaces(int i, std::uint8_t mask, std::uint8_t bit) const {
    const auto h = model_.cbf().faceValues(data_->obstacles[i]);
    const double floor = data_->floorOf(i);
    std::uint8_t kept = bit;
    for (int j = 0; j < kFaceCount; ++j) {
      if ((mask & (1u << j)) && h[j] >= floor) kept = static_cast<std::uint8_t>(kept | (1u << j));
    }
    return kept;
  }

  bool hasBound(int k, int channel, double sign) const {
    for (const BoundRow& b : bound_rows_) {
      if (b.k == k && b.channel == channel && b.sign == sign) return true;
    }
    return false;
  }

  // The right-hand side of bound row b: sign u <= boundOf(b).
  double boundOf(const BoundRow& b) const {
    Input lower;
    Input upper;
    model_.inputBounds(*data_, b.k, lower, upper);
    return b.sign > 0.0 ? upper[b.channel] : -lower[b.channel];
  }

  Input clipToBounds(int k, const Input& u) const {
    Input lower;
    Input upper;
    model_.inputBounds(*data_, k, lower, upper);
    return u.cwiseMax(lower).cwiseMin(upper);
  }

  // True if u_k is outside its box by more than tol.
  bool outsideBounds(int k, double tol) const {
    Input lower;
    Input upper;
    model_.inputBounds(*data_, k, lower, upper);
    return ((inputs_[k] - upper).array() > tol).any() || ((lower - inputs_[k]).array() > tol).any();
  }

  // Adds the bound rows of step k whose input is near its bound (within the share
  // 1 - bound_activation_ratio of the input limit); true if one was added.
  bool addNearBounds(int k) {
    bool added = false;
    const Eigen::Vector3d& limit = model_.settings().input_limit;
    Input lower;
    Input upper;
    model_.inputBounds(*data_, k, lower, upper);
    const double reach = 1.0 - settings_.bound_activation_ratio;
    for (int d = 0; d < 3; ++d) {
      const double u = inputs_[k][d];
      for (const double sign : {1.0, -1.0}) {
        const double bound = sign > 0.0 ? upper[d] : -lower[d];
        if (sign * u > bound - reach * limit[d] && !hasBound(k, d, sign)) {
          bound_rows_.push_back({k, d, sign});
          added = true;
        }
      }
    }
    return added;
  }

  // The SLSQP rows: per (step, face) the hull vertices of the working points with that face.
  // A point whose barrier floor differs from the others' shifts its own row, which breaks the
  // affine argument, so it always enters; so does a cell the exact check found violated after
  // pruning had left it out.
  void buildInnerRows(int points) {
    cbf_rows_.clear();
    // Points sharing the largest floor (0, or the controller's safety margin) are pruned
    // together; a point with its own floor (closer than that) always enters.
    double common_floor = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < points; ++i) common_floor = std::max(common_floor, data_->floorOf(i));
    for (int k = 0; k < n_; ++k) {
      for (int face = 0; face < kFaceCount; ++face) {
        group_.clear();
        const std::uint8_t bit = static_cast<std::uint8_t>(1u << face);
        for (int i = 0; i < points; ++i) {
          if (!(cells_.mask(cell(k, i)) & bit)) continue;
          if (data_->floorOf(i) != common_floor || cells_.forced(cell(k, i))) {
            cbf_rows_.push_back({k, i, face});
          } else {
            group_.push_back(i);
          }
        }
        convexHullVertices(data_->obstacles, group_, hull_);
        if (hull_.size() > 2) keepVerticesFacingTheRobot(k, face);
        for (int i : hull_) cbf_rows_.push_back({k, i, face});
      }
    }
  }

  // Among the hull vertices of a (step, face) group, keeps those that can minimise the row for
  // headings near the current iterate's. The row is w^T R(theta)(p - q) + const with
  // w = gamma n + omega J^T n, so it is smallest at the vertex extreme in direction
  // -R(theta)^T w, whose angle is theta + angle(n) + atan2(omega, gamma) + pi. A vertex is kept
  // if that angle, over theta_k +- kVertexHeadingWindow, can fall in its normal cone.
  // This is a heuristic on what SLSQP sees; the exact check after the run is the guarantee.
  void keepVerticesFacingTheRobot(int k, int face) {
    const Eigen::Vector2d n = faceNormal(face);
    const double from =
        bindingDirectionFrom(rollout_.states[k].z(), std::atan2(n.y(), n.x()), inputs_[k].z(),
                             model_.settings().cbf_rate, kVertexHeadingWindow);
    keepVerticesExtremeWithin(data_->obstacles, hull_, from, 2.0 * kVertexHeadingWindow, kept_);
    hull_.swap(kept_);
  }

  // One SLSQP run on the current working set from inputs_/slack_. False on NLopt failure.
  bool runInner(OcpSolution& sol, bool with_slack) {
    nlopt_opt opt = with_slack ? opt_slack_ : opt_hard_;
    const unsigned nx = static_cast<unsigned>((with_slack ? 4 : 3) * n_);
    nlopt_remove_inequality_constraints(opt);
    const unsigned m = static_cast<unsigned>(cbf_rows_.size() + bound_rows_.size());
    if (m > 0) {
      nlopt_add_inequality_mconstraint(opt, m, &SlsqpOcpSolver::constraints, this,
                                       tolerances_.data());
    }
    if (with_slack) {
      std::fill(bounds_scratch_.begin(), bounds_scratch_.begin() + 3 * n_, -HUGE_VAL);
      std::fill(bounds_scratch_.begin() + 3 * n_, bounds_scratch_.end(), 0.0);
      nlopt_set_lower_bounds(opt, bounds_scratch_.data());
    }
    nlopt_set_maxtime(opt, std::max(remainingTime(), 1e-4));
    running_ = opt;
    encode(inputs_, slack_, x_.data());
    last_nx_ = 0;  // force a fresh decode
    double f = 0.0;
    const nlopt_result result = nlopt_optimize(opt, x_.data(), &f);
    running_ = nullptr;
    sol.inner_solves += 1;
    sol.max_working_rows = std::max(sol.max_working_rows, static_cast<int>(cbf_rows_.size()));
    last_nx_ = 0;
    decode(nx, x_.data());
    if (!with_slack) std::fill(slack_.begin(), slack_.end(), 0.0);
    bool finite = std::isfinite(f);
    for (const Input& u : inputs_) finite = finite && u.allFinite();
    if (result == NLOPT_MAXTIME_REACHED || result == NLOPT_FORCED_STOP) {
      sol.status = SolveStatus::kTimeLimit;
      sol.message = "solve time budget used up";
      return false;
    }
    // NLOPT_FAILURE is SLSQP's "linearised constraints incompatible at this iterate" (or its LSQ
    // iteration limit): a statement about one linearisation, not about the problem. The point
    // it stopped at is checked against the rows like any other end point (the caller does).
    if (result < 0 && result != NLOPT_ROUNDOFF_LIMITED && result != NLOPT_FAILURE) {
      // nlopt_result_to_string() returns a short static name; the assignment fits the
      // message's reserved capacity.
      sol.message = "NLopt SLSQP failed: ";
      sol.message += nlopt_result_to_string(result);
      return false;
    }
    if (!finite) {
      sol.message = "SLSQP returned non-finite numbers";
      return false;
    }
    return true;
  }

  // Runs SLSQP and updates the working set until no exact row is violated and no binding row
  // changed its face. True when settled with an exactly feasible plan.
  bool runWorkingSetLoop(OcpSolution& sol, bool with_slack) {
    const int points = static_cast<int>(data_->obstacles.size());
    const double check_tol = 0.1 * settings_.feasibility_tolerance;
    const double binding_tol = settings_.feasibility_tolerance;
    sol.status = SolveStatus::kNumericalFailure;
    int restarts = 0;
    for (int outer = 0; outer < settings_.max_outer_iterations; ++outer) {
      if (timeUp()) {
        sol.status = SolveStatus::kTimeLimit;
        sol.message = "solve time budget used up";
        return false;
      }
      buildInnerRows(points);
      if (!runInner(sol, with_slack)) return false;
      if (innerViolation(with_slack) > binding_tol) {
        // SLSQP started outside the new rows and stopped there (NLopt before 2.8, which Debian
        // 12 ships, takes its ftol test at an infeasible iterate). Restart from u = 0 with
        // every working row re-faced at rest, where each row holds by construction.
        if (++restarts > 1) {
          // The same restart again: the plan at rest re-faces its points into rows that SLSQP
          // cannot meet from there, and the rest faces come back (a point at a corner of the
          // footprint whose largest face flips with a millimetre of motion). Another round
          // would repeat it.
          sol.status = SolveStatus::kOuterLimit;
          sol.message = "working set cycles between the faces at rest and the plan's";
          return false;
        }
        restartAtRest(points);
        if (!runInner(sol, with_slack)) return false;
        if (innerViolation(with_slack) > binding_tol) {
          sol.message = "SLSQP ended outside its own constraints, also from u = 0";
          return false;
        }
      }
      const bool exactly_feasible =
          model_.maxViolation(*data_, inputs_, slack_, rollout_) <= settings_.feasibility_tolerance;
      if (exactly_feasible && !with_slack) {
        anchor_ = inputs_;
        anchor_rollout_ = rollout_;
        anchor_is_plan_ = true;
      }

      // Every exact row at the new plan; a point with a violated row brings all of its
      // near-binding rows along, because violations of one point cluster in time and adding
      // them one solve at a time costs a full SLSQP run each.
      std::fill(point_violated_.begin(), point_violated_.end(), 0);
      cells_.beginRound();
      for (int k = 0; k < n_; ++k) {
        for (int i = 0; i < points; ++i) {
          const Point2& p = data_->obstacles[i];
          const int face = rowFace(rollout_, inputs_, k, i);
          const double r = model_.row(rollout_, inputs_, k, p, face, data_->floorOf(i)) + slack_[k];
          cell_face_[cell(k, i)] = static_cast<std::uint8_t>(face);
          cell_value_[cell(k, i)] = r;
          if (cells_.mask(cell(k, i)) == 0 && r < -check_tol) point_violated_[i] = 1;
        }
      }
      bool changed = false;
      for (int k = 0; k < n_; ++k) {
        for (int i = 0; i < points; ++i) {
          const Point2& p = data_->obstacles[i];
          const double floor = data_->floorOf(i);
          const int face = cell_face_[cell(k, i)];
          const std::uint8_t bit = static_cast<std::uint8_t>(1u << face);
          const double r = cell_value_[cell(k, i)];
          std::uint8_t& mask = cells_.mask(cell(k, i));
          std::uint8_t& history = cells_.history(cell(k, i));
          if (mask == 0) {
            if (r < -check_tol || (point_violated_[i] && r < settings_.working_set_margin)) {
              const int anchor_face = rowFace(anchor_rollout_, anchor_, k, i);
              mask = static_cast<std::uint8_t>(1u << anchor_face);
              history = mask;
              changed = true;
            }
            continue;
          }
          if (mask & bit) {
            if (r < -check_tol && !cells_.forced(cell(k, i))) {
              // Right face, yet violated: pruning left this vertex out of SLSQP.
              cells_.forced(cell(k, i)) = 1;
              changed = true;
            }
            continue;
          }
          // The exact face left the frozen one(s): re-face only if it matters.
          double frozen = std::numeric_limits<double>::infinity();
          for (int j = 0; j < kFaceCount; ++j) {
            if (mask & (1u << j)) {
              frozen = std::min(frozen, model_.row(rollout_, inputs_, k, p, j, floor) + slack_[k]);
            }
          }
          if (r < -check_tol || frozen < binding_tol) {
            const std::uint8_t before = mask;
            mask = (history & bit) ? keepBothFaces(i, mask, bit) : bit;  // cycling
            history = static_cast<std::uint8_t>(history | bit);
            changed = true;
            cells_.noteRefacing(i, k, before, mask);
          } else {
            stale_cells_.push_back(static_cast<int>(cell(k, i)));
          }
        }
      }
      for (int k = 0; k < n_; ++k) {
        if (outsideBounds(k, check_tol)) changed |= addNearBounds(k);
      }
      cells_.propagateRefacing(points);
      if (changed) {
        // SLSQP runs again anyway: bring every working row whose face went stale up to the
        // current plan too, or it flips one run later.
        for (int c : stale_cells_) {
          const std::uint8_t bit = static_cast<std::uint8_t>(1u << cell_face_[c]);
          cells_.mask(c) = (cells_.history(c) & bit) ? static_cast<std::uint8_t>(cells_.mask(c) | bit)
                                                   : bit;
          cells_.history(c) = static_cast<std::uint8_t>(cells_.history(c) | bit);
        }
      }
      stale_cells_.clear();
      if (!changed) return true;
    }
    sol.status = SolveStatus::kOuterLimit;
    sol.message = "working set did not settle within max_outer_iterations";
    return false;
  }

  // One predictor step from inputs_: the QP d = argmin 1/2 |d|^2 + g^T d s.t. r + A d >= 0 over
  // the current SLSQP rows, in the preconditioned variables (the cost Hessian is close to the
  // identity there), solved approximately by dual coordinate ascent (Hildreth). inputs_ moves
  // to the predicted plan, clipped into the input box. Every working cell then takes the face
  // its point has there, and every cell violated there joins, with that face. A point inside
  // the footprint at the prediction keeps its face: faces read through a wall are wrong.
  // Returns whether any cell changed.
  bool predictFaces(int points) {
    const unsigned nx = static_cast<unsigned>(3 * n_);
    buildInnerRows(points);
    const Eigen::Index rows = static_cast<Eigen::Index>(cbf_rows_.size());
    encode(inputs_, slack_, x_.data());
    last_nx_ = 0;
    objective(nx, x_.data(), x_grad_.data(), this);  // decodes x_ and fills the cost gradient
    values_.resize(static_cast<std::size_t>(rows));
    for (Eigen::Index c = 0; c < rows; ++c) {
      const CbfRow& row = cbf_rows_[static_cast<std::size_t>(c)];
      values_[static_cast<std::size_t>(c)] =
          model_.row(rollout_, inputs_, row.k, data_->obstacles[row.point], row.face,
                     data_->floorOf(row.point));
      rowGradientInVariables(static_cast<unsigned>(c), nx);  // gradient of c = -r
      for (unsigned j = 0; j < nx; ++j) qp_rows_(j, c) = -row_gradient_y_[j];
      row_norms_[c] = qp_rows_.col(c).squaredNorm();
    }
    Eigen::VectorXd& d = predicted_step_;
    d = -Eigen::Map<const Eigen::VectorXd>(x_grad_.data(), nx);
    hildrethQp(qp_rows_, rows, values_, row_norms_, kPredictionSweeps, 1e-6, multipliers_, d);
    if (!d.allFinite()) return false;  // keep the warm start
    for (unsigned j = 0; j < nx; ++j) x_[j] += d[j];
    last_nx_ = 0;
    decode(nx, x_.data());
    for (int k = 0; k < n_; ++k) {
      inputs_[k] = clipToBounds(k, inputs_[k]);
      addNearBounds(k);
    }
    model_.computeRollout(inputs_, rollout_);
    last_nx_ = 0;

    bool changed = false;
    const FootprintCbf& cbf = model_.cbf();
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < points; ++i) {
        const Point2& p = data_->obstacles[i];
        const Point2 body = FootprintCbf::bodyFramePoint(rollout_.states[k], p);
        if (!(cbf.barrier(body) > 0.0)) continue;
        const int face = rowFace(rollout_, inputs_, k, i);
        const std::uint8_t bit = static_cast<std::uint8_t>(1u << face);
        std::uint8_t& mask = cells_.mask(cell(k, i));
        if (mask != 0) {
          if (!(mask & bit)) {
            mask = bit;
            cells_.history(cell(k, i)) |= bit;
            changed = true;
          }
        } else if (model_.row(rollout_, inputs_, k, p, face, data_->floorOf(i)) < 0.0) {
          mask = bit;
          cells_.history(cell(k, i)) = bit;
          changed = true;
        }
      }
    }
    return changed;
  }

  // Whether u = 0 keeps every exact row and bound (it does for every point outside its floor).
  bool restIsFeasible() {
    std::fill(slack_.begin(), slack_.end(), 0.0);
    return model_.maxViolation(*data_, zero_inputs_, slack_, zero_rollout_) <=
           settings_.feasibility_tolerance;
  }

  // u = 0, no slack, every working cell on its face at rest and the SLSQP rows rebuilt there:
  // every row SLSQP then sees holds (gamma (h_0 - h_floor) >= 2 b_i, setPointBackoffs).
  void restartAtRest(int points) {
    for (auto& u : inputs_) u.setZero();
    std::fill(slack_.begin(), slack_.end(), 0.0);
    model_.computeRollout(inputs_, rollout_);
    last_nx_ = 0;
    refaceAtRest(points);
    buildInnerRows(points);
  }

  // Every working cell takes the face its point has at rest (x_k = 0 for all k). At rest every
  // row is gamma (h_j - h_floor), so both RowFace rules pick the largest face there; a
  // too-close near end beside a corner, separated by both faces at its floor, takes
  // searchFace().
  void refaceAtRest(int points) {
    const FootprintCbf& cbf = model_.cbf();
    for (int i = 0; i < points; ++i) {
      const int at_rest = cbf.activeFace(data_->obstacles[i]);
      for (int k = 0; k < n_; ++k) {
        const std::uint8_t bit = static_cast<std::uint8_t>(1u << searchFace(k, i, at_rest));
        std::uint8_t& mask = cells_.mask(cell(k, i));
        if (mask != 0) {
          mask = bit;
          cells_.history(cell(k, i)) |= bit;
        }
      }
    }
  }

  // Largest violation of the rows SLSQP was given, at inputs_/slack_.
  double innerViolation(bool with_slack) {
    const unsigned nx = static_cast<unsigned>((with_slack ? 4 : 3) * n_);
    const unsigned m = static_cast<unsigned>(cbf_rows_.size() + bound_rows_.size());
    if (m == 0) return 0.0;
    values_.resize(m);
    encode(inputs_, slack_, x_.data());
    last_nx_ = 0;
    constraints(m, values_.data(), nx, x_.data(), nullptr, this);
    double worst = 0.0;
    for (unsigned i = 0; i < m; ++i) worst = std::max(worst, values_[i]);
    return std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
  }

  // Gradient (in the SLSQP variables, hard formulation) of NLopt row `index` (c = -r) into
  // row_gradient_y_, at the state decoded last.
  void rowGradientInVariables(unsigned index, unsigned nx) {
    double* g = row_gradient_y_.data();
    if (index < cbf_rows_.size()) {
      const CbfRow& row = cbf_rows_[index];
      const Point2& p = data_->obstacles[row.point];
      model_.rowGradient(rollout_, inputs_, row.k, p, row.face, data_->floorOf(row.point),
                         row_grad_);
      toVariableGradient(row_grad_, row.k, -1.0, g);
      return;
    }
    const BoundRow& b = bound_rows_[index - cbf_rows_.size()];
    std::fill(g, g + nx, 0.0);
    for (int j = b.k; j < n_; ++j) {
      g[b.channel * n_ + j] = b.sign * preconditioner_.inputSensitivity(b.channel, b.k, j);
    }
  }

  // ---- bookkeeping ------------------------------------------------------------------------
  // The earlier of the budget and the caller's deadline (stop_at_). NLopt checks its maxtime
  // only between SLSQP iterations, and one iteration with many rows can take tens of ms: the
  // callbacks check the clock too and stop the run (nlopt_force_stop) once it is late.
  double remainingTime() const {
    return std::chrono::duration<double>(stop_at_ - Clock::now()).count();
  }
  bool timeUp() const { return remainingTime() <= 0.0; }
  void stopIfLate() {
    if (running_ != nullptr && Clock::now() >= stop_at_) nlopt_force_stop(running_);
  }

  void finish(OcpSolution& sol, const InputSequence& inputs) {
    sol.inputs = inputs;
    sol.slack = slack_;
    if (!sol.used_slack) std::fill(sol.slack.begin(), sol.slack.end(), 0.0);
    model_.computeRollout(sol.inputs, sol.rollout);
    sol.cost = model_.cost(*data_, sol.inputs, sol.slack, sol.rollout, nullptr, nullptr);
    sol.max_violation = model_.maxViolation(*data_, sol.inputs, sol.slack, sol.rollout);
    sol.evaluations = evaluations_;
    if (sol.status == SolveStatus::kConverged &&
        !(sol.max_violation <= settings_.feasibility_tolerance)) {
      sol.status = SolveStatus::kNumericalFailure;
      sol.message = "plan fails the exact constraint check";
    }
  }

  OcpModel model_;
  SolverSettings settings_;
  int n_;
  int max_points_;
  InputPreconditioner preconditioner_;
  FaceCells cells_;
  nlopt_opt opt_hard_ = nullptr;
  nlopt_opt opt_slack_ = nullptr;

  const OcpData* data_ = nullptr;
  Clock::time_point start_;
  Clock::time_point deadline_ = Clock::time_point::max();  ///< setDeadline()
  Clock::time_point stop_at_;     ///< this solve's end: the earlier of budget and deadline
  nlopt_opt running_ = nullptr;   ///< the SLSQP run in progress, for nlopt_force_stop
  int evaluations_ = 0;

  InputSequence inputs_;
  std::vector<double> slack_;
  // The last plan that passed the exact check (u = 0 if none yet): newly violated rows take
  // their face from it, because faces read at an infeasible iterate (a plan through a wall
  // sees the wall behind it) describe the wrong side of the point.
  InputSequence anchor_;
  Rollout anchor_rollout_;
  bool anchor_is_plan_ = false;  // false: the anchor is u = 0 put in for want of a plan
  Rollout rollout_;
  InputSequence grad_u_;
  std::vector<double> grad_s_;
  InputSequence row_grad_;
  std::vector<double> x_;
  std::vector<double> last_x_;
  unsigned last_nx_ = 0;
  std::vector<double> tolerances_;
  std::vector<double> bounds_scratch_;

  std::vector<CbfRow> cbf_rows_;
  std::vector<BoundRow> bound_rows_;
  std::vector<int> group_;
  std::vector<int> hull_;
  std::vector<int> kept_;
  std::vector<double> cell_value_;        // per (k, point): exact row at the last plan
  std::vector<std::uint8_t> cell_face_;   // per (k, point): exact face at the last plan
  std::vector<std::uint8_t> point_violated_;
  std::vector<double> point_backoff_;  // per point: the backoff of its rows in SLSQP
  std::vector<int> stale_cells_;  // working cells whose face changed but did not matter

  InputSequence zero_inputs_;
  Rollout zero_rollout_;
  std::vector<double> values_;
  std::vector<double> row_gradient_y_;
  Eigen::MatrixXd qp_rows_;        // predictor: gradients of its QP rows, one per column
  std::vector<double> x_grad_;
  Eigen::VectorXd multipliers_;    // predictor: dual variables of its QP rows
  Eigen::VectorXd row_norms_;      // predictor: squared norms of its QP row gradients
  Eigen::VectorXd predicted_step_; // predictor: the QP step in the SLSQP variables
};

}  // namespace

std::unique_ptr<OcpSolver> makeSlsqpSolver(const OcpModel& model, const SolverSettings& settings,
                                           int max_obstacles) {
  return std::make_unique<SlsqpOcpSolver>(model, settings, max_obstacles);
}

}  // namespace iwander_cbmpc
