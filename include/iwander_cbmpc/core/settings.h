// Settings of the CB-MPC controller: the one source of truth for every parameter.
//
// Defaults are the paper's Table II where the paper gives a value; every other default is
// marked "not in the paper" with the reason for the value chosen.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace iwander_cbmpc {

/// Admittance model M xdd + D xd = F, diagonal in (x, y, theta). Paper Eq. (1), Table II.
struct AdmittanceSettings {
  Eigen::Vector3d mass{20.0, 20.0, 20.0};     ///< M_adm diagonal [kg, kg, kg m^2]
  Eigen::Vector3d damping{20.0, 20.0, 20.0};  ///< D_adm diagonal [N s/m, N s/m, N m s/rad]
};

/// Rectangular footprint centred on the base frame. Paper Sec. II: L = 0.9 m, W = 0.8 m.
struct FootprintSettings {
  double half_length = 0.45;  ///< a = L/2, along body x [m]
  double half_width = 0.40;   ///< b = W/2, along body y [m]
};

/// Which face's row a CBF constraint imposes on a point (footprint_cbf.h).
enum class RowFace : int {
  kLargestValue = 0,  ///< j* = argmax_j h_j: paper Eq. (12b), the solver benchmark's definition
  kLargestRow = 1,    ///< the separating face (h_j >= h_floor) with the largest row; else j*
};

/// "largest_value" or "largest_row" (toString's names); false for anything else.
const char* toString(RowFace rule);
bool parseRowFace(const std::string& text, RowFace& rule);

/// What the effort term R and the jerk term K of the OCP's cost measure (ocp_model.h).
enum class InputPenalty : int {
  /// The input itself: sum_k ||u_k||^2_R and sum_k ||d2u_k/dt2||^2_K, paper Eq. (3) read
  /// literally, and the solver benchmark's definition. R pulls every command toward zero: with
  /// Table II's weights the walker settles well below the admittance velocity F / D, and K holds
  /// it back while the reference accelerates (docs/transparency.md has both figures).
  kAbsolute = 0,
  /// The input's deviation from u_ref, the input that moves the base along the admittance
  /// reference (ocp_model.h): the paper's "penalizing deviations from the reference trajectory
  /// in state and control space". In free space u = u_ref costs nothing: the walker feels
  /// exactly like its admittance model, with the model's own acceleration and jerk.
  kReferenceDeviation = 1,
};

/// "absolute" or "reference_deviation" (toString's names); false for anything else.
const char* toString(InputPenalty term);
bool parseInputPenalty(const std::string& text, InputPenalty& term);

/// The optimal control problem of paper Eq. (12) with the slack penalty made explicit.
struct OcpSettings {
  int horizon_steps = 20;                          ///< N_c [steps] (Table II)
  double step_s = 0.1;                             ///< T [s] (Table II)
  Eigen::Vector3d weight_tracking{15.0, 15.0, 45.0};  ///< Q diagonal on (x, y, theta) (Table II)
  Eigen::Vector3d weight_effort{25.0, 25.0, 50.0};    ///< R diagonal on (vx, vy, omega) (Table II)
  Eigen::Vector3d weight_jerk{0.1, 0.1, 0.3};         ///< K diagonal on d2u/dt2 (Table II)
  double cbf_rate = 1.0;                           ///< gamma [1/s] (Table II; typical 0.2 .. 1.5)
  /// |u_d| <= input_limit_d [m/s, m/s, rad/s]. Not in the paper: the walker's drive limits,
  /// equal to the solver benchmark's u_max.
  Eigen::Vector3d input_limit{1.0, 1.0, 1.5};
  /// rho_1 s + rho_2 s^2 per step. Not in the paper (it does not say how the slack is
  /// penalised). The solver uses the slack only when the hard problem gives no plan and not
  /// even u = 0 keeps the rows (a point inside the footprint with floor 0); a finite rho_1 is
  /// not an exact penalty here: a walker wedged between nearly opposite rows carries
  /// multipliers above 1e4 (docs/solver-contact.md).
  double slack_weight_linear = 1e4;
  double slack_weight_quadratic = 1e4;
  int max_obstacles = 20;                          ///< N_obs, points entering the OCP (Sec. II-A)
  /// Distance the controller keeps from every point [m]: each point's barrier floor is
  /// min(h_0, safety_margin), so a point farther away may approach to the margin and one already
  /// closer may not come closer. Not in the paper (its CBF rests at h = 0). Without it the walker
  /// settles within micrometres of a wall, where sensing latency and the churn of the thinned
  /// point set let points slip inside the footprint (seen in a loaded rostest). The solver
  /// benchmark passes its problems with floors 0, as its definition requires.
  double safety_margin = 0.01;
  /// Which face a CBF row imposes beyond a corner of the footprint (footprint_cbf.h). Not in the
  /// paper, which takes the larger face value: with it the walker froze with two diagonally
  /// opposite corners against the walls of narrow corridors (README, campaign). The solver
  /// benchmark keeps the paper's rule, as its definition requires.
  RowFace row_face = RowFace::kLargestRow;
  /// With kLargestRow, the smaller face beyond a corner holds a point only if it separates the
  /// point by this much more than its floor [m]. Not in the paper. The points are a thinned
  /// sample of surfaces; a surface can run from a point beside the corner across the front of
  /// the larger face (a door jamb 2 mm beside the walker's side, seen 10 cm apart until the
  /// finer near-field points appear). With 0 the walker drove at such a jamb at 0.5 m/s and met
  /// it (3 collisions in the 1000-episode campaign); 2 cm keeps the paper's face there. The face
  /// that separates a point at the start of the horizon needs no margin, nor does a point that
  /// starts within this distance of a corner, whose floor is then its smaller face value
  /// (footprint_cbf.h: the near field, and a corner LiDAR's too-close near ends, are dense).
  double corner_face_margin = 0.02;
  /// A too-close near end (a LiDAR on a corner read "too close" on that beam) within
  /// corner_face_margin of the corner is held by either face of the corner when its beam makes at
  /// least this angle with both faces' lines [rad], else by the larger face only (0.2618 = 15
  /// deg; pi/4 keeps the larger face always). Not in the paper. An obstacle that enters a
  /// LiDAR's range_min on such a beam lies at least range_min sin(angle) beside the face the
  /// walker slides along (1.55 cm for 6 cm); beams closer to that line stop the slide. With
  /// pi/4 near ends of a wall 4 cm beside a corner froze the walker in corridor gaps 16 cm
  /// wider than itself; with 0 it slid past clutter with 0.2 mm to spare (footprint_cbf.h).
  double near_end_beam_angle = 0.2618;
  /// What the effort weight R penalises in step() (InputPenalty). The paper's text reads both
  /// ways; reference_deviation makes the walker as heavy as its admittance model and no heavier
  /// (docs/transparency.md). solve() takes the terms from its OcpData: the solver benchmark keeps
  /// the literal terms, as its definition requires.
  InputPenalty effort_term = InputPenalty::kReferenceDeviation;
  /// What the jerk weight K penalises in step(): with reference_deviation the second difference
  /// of u - u_ref, so the walker accelerates with its model instead of lagging it; K still
  /// smooths every deviation the barriers impose (docs/transparency.md).
  InputPenalty jerk_term = InputPenalty::kReferenceDeviation;
  /// In step(), each yaw rate of the plan lies between 0 and the admittance reference's yaw
  /// rate at that step, widened by this band on both sides [rad/s]; negative: no such bound.
  /// Not in the paper. Yaw is the one motion the barriers never need (stopping is always
  /// safe), and an optimiser free to yaw used it to keep a front corner off a box's end,
  /// against the user's torque, into a heading at which a gap 5 cm wider than the walker no
  /// longer fits: it froze there with two opposite corners at the walls (campaign). The
  /// walker may turn with the user, slower or not at all, never against them beyond the band.
  /// The band is small because it adds up: creeping 50 s through a gap 6.6 cm wider than the
  /// walker, a plan that spent 2e-4 rad/s of it against the user's torque to keep a front
  /// corner off the wall turned the walker 0.5 deg into the skew that held it there (campaign).
  /// Not 0: with the yaw rate fixed where the reference's is 0, the working set cycled once
  /// in the same gap. The solver benchmark's problem has no such bound, as its definition
  /// requires.
  double yaw_band = 1e-5;
};

/// How the OCP is solved (NLopt LD_SLSQP inside a checked working-set loop). Not in the paper.
struct SolverSettings {
  /// Tolerance NLopt applies to each inner inequality row [same unit as the row, m/s].
  double inner_constraint_tolerance = 1e-8;
  /// SLSQP sees every CBF row as r >= backoff, so that the returned plan keeps a margin over
  /// NLopt's tolerance: a walker held at a wall rests at h >= backoff / gamma > 0 [m/s]. Per
  /// point at most gamma (h_0 - h_floor) / 2, so that u = 0 keeps every row SLSQP sees (a point
  /// within the safety margin gets none).
  double constraint_backoff = 1e-7;
  /// The returned plan must satisfy every exact CBF row to this plus its slack [m/s].
  double feasibility_tolerance = 1e-6;
  /// Relative change of the cost at which one inner SLSQP solve stops. 5e-8 keeps 196 of the
  /// benchmark's 200 n20 instances within 1e-3 of the best known cost (as 1e-9 does) at a
  /// fifth less solve time; 1e-7 loses one more instance.
  double relative_cost_tolerance = 5e-8;
  int max_inner_iterations = 200;   ///< SLSQP iterations per inner solve
  int max_outer_iterations = 16;    ///< working-set updates per step
  /// Wall-clock budget of one step [s]; well inside the control period T.
  double max_solve_time_s = 0.05;
  /// A CBF row whose value at the warm-start rollout is below this enters the first working
  /// set [m/s]; rows above it are only checked.
  double working_set_margin = 0.05;
  /// An input bound enters the working set when |u| exceeds this fraction of the limit.
  double bound_activation_ratio = 0.95;
};

/// The braking profile used whenever the optimiser's answer cannot be trusted. Not in the
/// paper. Values are gentle enough for a frail user standing in the frame.
struct BrakingSettings {
  Eigen::Vector3d deceleration{1.0, 1.0, 2.0};  ///< |du/dt| limit [m/s^2, m/s^2, rad/s^2]
  Eigen::Vector3d jerk{4.0, 4.0, 8.0};          ///< |d2u/dt2| limit [m/s^3, m/s^3, rad/s^3]
};

/// Variable-admittance baseline (AC) of paper Sec. III-E. D_max, d_0, d_min from Table II;
/// the paper tuned M, D per subject (PBO) and does not give them, so the AC starts from the
/// CB-MPC's admittance.
struct VariableAdmittanceSettings {
  AdmittanceSettings admittance;
  double max_extra_damping = 400.0;  ///< D_max [N s/m]
  double activation_distance = 0.8;  ///< d_0: no extra damping beyond it [m]
  double saturation_distance = 0.1;  ///< d_min: full extra damping inside it [m]
  /// Not in the paper, which sums dD over "each detected obstacle": points closer than this to
  /// each other belong to one obstacle (single linkage), and each obstacle adds one term, from
  /// its point nearest the footprint. 0 makes every point an obstacle of its own [m].
  double obstacle_cluster_gap = 0.2;
};

/// One violated bound: the settings key (e.g. "ocp.horizon_steps") and what is wrong with it.
struct SettingsViolation {
  std::string key;
  std::string message;
};

/// Everything the CB-MPC controller needs.
struct CbmpcSettings {
  AdmittanceSettings admittance;
  FootprintSettings footprint;
  OcpSettings ocp;
  SolverSettings solver;
  BrakingSettings braking;

  /// Every violated bound, one entry each; empty when the settings are usable.
  std::vector<SettingsViolation> validate() const;
};

std::vector<SettingsViolation> validate(const VariableAdmittanceSettings& settings);

/// "key: message" lines joined by "; ", for logs and error strings.
std::string describe(const std::vector<SettingsViolation>& violations);

}  // namespace iwander_cbmpc
