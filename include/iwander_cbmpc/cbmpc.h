/*
 * cbmpc.h: C API of the iwander_cbmpc controller (C99, usable from C, Python ctypes, MATLAB).
 *
 * Shape (after OSQP and NLopt):
 *  - an opaque handle made by cbmpc_create() from a settings struct that cbmpc_default_settings()
 *    fills with the paper's Table II values; every allocation happens in cbmpc_create();
 *  - every call returns a cbmpc_status; cbmpc_status_string() names it and
 *    cbmpc_last_error() gives the handle's message for the last failed call;
 *  - a step's outcome (solved / solved with slack / fallback and why) is separate from the
 *    call status: a call can succeed and still brake;
 *  - inputs are borrowed with explicit lengths, outputs are caller-allocated arrays;
 *  - no exception, abort or print crosses this boundary; cbmpc_destroy(NULL) is a no-op.
 *
 * Units are SI: m, s, rad, N, N m. Frames: everything is in the base frame at the current
 * control step (the start frame of the horizon). Arrays of vectors are row-major:
 * `u[3 * k + d]` is channel d (vx, vy, omega) of step k; `states[3 * k + d]` is (x, y, theta).
 *
 * On a step with invalid input (non-finite numbers, more points than max_obstacles) the call
 * returns an error status AND the handle commands the braking profile: the getters then return
 * the braking command with outcome CBMPC_OUTCOME_FALLBACK, reason CBMPC_FALLBACK_INVALID_INPUT.
 * The safe default is to slow down and stop.
 */
#ifndef IWANDER_CBMPC_CBMPC_H
#define IWANDER_CBMPC_CBMPC_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(CBMPC_BUILDING_LIBRARY)
#define CBMPC_API __attribute__((visibility("default")))
#else
#define CBMPC_API
#endif

/** Version of this header; cbmpc_version() reports the library's. */
#define CBMPC_VERSION_MAJOR 0
#define CBMPC_VERSION_MINOR 2
#define CBMPC_VERSION_PATCH 0

typedef struct cbmpc_controller cbmpc_controller;

/** Call status. Each invalid setting has its own code. */
typedef enum cbmpc_status {
  CBMPC_OK = 0,
  CBMPC_ERROR_NULL_ARGUMENT = 1,      /**< a required pointer was NULL */
  CBMPC_ERROR_INVALID_INPUT = 2,      /**< non-finite numbers or inconsistent lengths */
  CBMPC_ERROR_TOO_MANY_POINTS = 3,    /**< more obstacle points than max_obstacles */
  CBMPC_ERROR_BUFFER_TOO_SMALL = 4,   /**< an output array is shorter than required */
  CBMPC_ERROR_OUT_OF_MEMORY = 5,
  CBMPC_ERROR_INTERNAL = 6,           /**< a bug: please report the cbmpc_last_error() text */
  CBMPC_ERROR_NO_RESULT = 7,          /**< a getter was called before any step or solve */
  /* Invalid settings, one code per field (see cbmpc_settings for the bounds). */
  CBMPC_ERROR_INVALID_ADMITTANCE_MASS = 20,
  CBMPC_ERROR_INVALID_ADMITTANCE_DAMPING = 21,
  CBMPC_ERROR_INVALID_FOOTPRINT_HALF_LENGTH = 22,
  CBMPC_ERROR_INVALID_FOOTPRINT_HALF_WIDTH = 23,
  CBMPC_ERROR_INVALID_HORIZON_STEPS = 24,
  CBMPC_ERROR_INVALID_STEP_TIME = 25,
  CBMPC_ERROR_INVALID_WEIGHT_TRACKING = 26,
  CBMPC_ERROR_INVALID_WEIGHT_EFFORT = 27,
  CBMPC_ERROR_INVALID_WEIGHT_JERK = 28,
  CBMPC_ERROR_INVALID_CBF_RATE = 29,
  CBMPC_ERROR_INVALID_INPUT_LIMIT = 30,
  CBMPC_ERROR_INVALID_SLACK_WEIGHT_LINEAR = 31,
  CBMPC_ERROR_INVALID_SLACK_WEIGHT_QUADRATIC = 32,
  CBMPC_ERROR_INVALID_MAX_OBSTACLES = 33,
  CBMPC_ERROR_INVALID_INNER_CONSTRAINT_TOLERANCE = 34,
  CBMPC_ERROR_INVALID_FEASIBILITY_TOLERANCE = 35,
  CBMPC_ERROR_INVALID_RELATIVE_COST_TOLERANCE = 36,
  CBMPC_ERROR_INVALID_MAX_INNER_ITERATIONS = 37,
  CBMPC_ERROR_INVALID_MAX_OUTER_ITERATIONS = 38,
  CBMPC_ERROR_INVALID_MAX_SOLVE_TIME = 39,
  CBMPC_ERROR_INVALID_WORKING_SET_MARGIN = 40,
  CBMPC_ERROR_INVALID_BOUND_ACTIVATION_RATIO = 41,
  CBMPC_ERROR_INVALID_BRAKING_DECELERATION = 42,
  CBMPC_ERROR_INVALID_BRAKING_JERK = 43,
  CBMPC_ERROR_INVALID_CONSTRAINT_BACKOFF = 44,
  CBMPC_ERROR_INVALID_SAFETY_MARGIN = 45,
  CBMPC_ERROR_INVALID_ROW_FACE = 46,
  CBMPC_ERROR_INVALID_CORNER_FACE_MARGIN = 47
} cbmpc_status;

/** What the step commanded. */
typedef enum cbmpc_outcome {
  CBMPC_OUTCOME_SOLVED = 0,             /**< optimal plan, no CBF row uses its slack */
  CBMPC_OUTCOME_SOLVED_WITH_SLACK = 1,  /**< plan of the slack-relaxed problem */
  CBMPC_OUTCOME_FALLBACK = 2            /**< braking profile; see cbmpc_fallback_reason */
} cbmpc_outcome;

typedef enum cbmpc_fallback_reason {
  CBMPC_FALLBACK_NONE = 0,
  CBMPC_FALLBACK_INVALID_INPUT = 1,
  CBMPC_FALLBACK_SOLVER_FAILURE = 2,
  CBMPC_FALLBACK_TIME_LIMIT = 3,
  CBMPC_FALLBACK_NON_FINITE = 4,
  CBMPC_FALLBACK_RECHECK_FAILED = 5
} cbmpc_fallback_reason;

/** All parameters. Fill with cbmpc_default_settings() and change what you need. */
typedef struct cbmpc_settings {
  double admittance_mass[3];        /**< M_adm diag [kg, kg, kg m^2], > 0 (20, 20, 20) */
  double admittance_damping[3];     /**< D_adm diag [N s/m, N s/m, N m s/rad], > 0 (20, 20, 20) */
  double footprint_half_length;     /**< a [m], > 0 (0.45) */
  double footprint_half_width;      /**< b [m], > 0 (0.40) */
  int horizon_steps;                /**< N, 2..200 (20) */
  double step_time;                 /**< T [s], > 0 (0.1) */
  double weight_tracking[3];        /**< Q diag, > 0 (15, 15, 45) */
  double weight_effort[3];          /**< R diag, > 0 (25, 25, 50) */
  double weight_jerk[3];            /**< K diag, >= 0 (0.1, 0.1, 0.3) */
  double cbf_rate;                  /**< gamma [1/s], > 0 (1) */
  double input_limit[3];            /**< |u| bound [m/s, m/s, rad/s], > 0 (1, 1, 1.5) */
  double slack_weight_linear;       /**< rho_1, >= 0 (1e4) */
  double slack_weight_quadratic;    /**< rho_2, > 0 (1e4) */
  int max_obstacles;                /**< N_obs, 0..1000 (20) */
  double safety_margin;             /**< distance kept from every point by cbmpc_step [m], >= 0 (0.01);
                                         cbmpc_solve_problem uses the exact problem (0) */
  int row_face;                     /**< face a CBF row imposes beyond a footprint corner in
                                         cbmpc_step: 0 the larger face value (paper Eq. 12b),
                                         1 the separating face with the larger row (1);
                                         cbmpc_solve_problem uses the paper's (0) */
  double corner_face_margin;        /**< with row_face 1, the smaller face must separate the
                                         point by floor + this [m], >= 0 (0.02) */
  double inner_constraint_tolerance; /**< NLopt row tolerance [m/s], > 0 (1e-8) */
  double constraint_backoff;        /**< SLSQP imposes rows >= this [m/s], 0..0.1 (1e-7) */
  double feasibility_tolerance;     /**< exact re-check tolerance [m/s], > 0 (1e-6) */
  double relative_cost_tolerance;   /**< SLSQP ftol_rel, > 0 (5e-8) */
  int max_inner_iterations;         /**< SLSQP evaluations per run, 1..100000 (200) */
  int max_outer_iterations;         /**< working-set updates per step, 1..1000 (16) */
  double max_solve_time;            /**< budget per step [s], > 0 (0.05) */
  double working_set_margin;        /**< first working set: rows below this [m/s], >= 0 (0.05) */
  double bound_activation_ratio;    /**< bounds enter above this fraction, (0, 1] (0.95) */
  double braking_deceleration[3];   /**< fallback [m/s^2, m/s^2, rad/s^2], > 0 (1, 1, 2) */
  double braking_jerk[3];           /**< fallback [m/s^3, m/s^3, rad/s^3], > 0 (4, 4, 8) */
} cbmpc_settings;

/** One control period's measurements, all in the base frame now. */
typedef struct cbmpc_step_input {
  double wrench[3];          /**< user wrench [Fx N, Fy N, tau_z N m] */
  double velocity[3];        /**< measured base velocity, body frame [m/s, m/s, rad/s] */
  const double* points;      /**< 2 * n_points doubles (x0, y0, x1, y1, ...) [m]; may be NULL if n_points = 0 */
  size_t n_points;           /**< at most max_obstacles */
} cbmpc_step_input;

/** One OCP with an explicit reference and history (the solver benchmark's problem). */
typedef struct cbmpc_problem {
  const double* reference;   /**< 3 * (N + 1) doubles: x_ref_0 .. x_ref_N (row 0 = 0) */
  double previous_input[3];  /**< u_{-1} */
  double previous_input2[3]; /**< u_{-2} */
  const double* warm_start;  /**< 3 * N doubles, or NULL for zeros */
  const double* points;      /**< 2 * n_points doubles [m]; may be NULL if n_points = 0 */
  size_t n_points;
} cbmpc_problem;

/** Scalars of the last step or solve. */
typedef struct cbmpc_step_info {
  cbmpc_outcome outcome;
  cbmpc_fallback_reason fallback_reason;
  double command[3];           /**< u_0 sent to the motors */
  double min_clearance;        /**< nearest point to the footprint now [m]; +inf without points */
  double min_predicted_barrier; /**< min over points and steps of h(x_k) [m]; +inf without points */
  double max_slack;            /**< largest s_k [m/s] */
  int intrusions;              /**< points inside the footprint at the start */
  double max_violation;        /**< exact constraint violation of the plan [m/s] */
  double cost;                 /**< J of the plan (0 when braking) */
  double max_multiplier_sum;   /**< always 0: no multiplier certificate is computed (the slack
                                    is used only when the hard problem has no solution) */
  int iterations;              /**< SLSQP objective evaluations */
  int inner_solves;            /**< SLSQP runs (working-set updates) */
  int working_rows;            /**< most CBF rows in one SLSQP run */
  double solve_time;           /**< wall-clock of the call [s] */
  int horizon_steps;           /**< N, the length of the plan arrays */
  size_t n_points;             /**< points of the step, the width of the face array */
} cbmpc_step_info;

/** "0.1.0": the library's version (may differ from the header's CBMPC_VERSION_*). */
CBMPC_API const char* cbmpc_version(void);

/** A static string naming the status; never NULL. */
CBMPC_API const char* cbmpc_status_string(cbmpc_status status);
CBMPC_API const char* cbmpc_outcome_string(cbmpc_outcome outcome);
CBMPC_API const char* cbmpc_fallback_reason_string(cbmpc_fallback_reason reason);

/** Writes the defaults (paper Table II and the documented values) into every field. */
CBMPC_API cbmpc_status cbmpc_default_settings(cbmpc_settings* settings);

/** CBMPC_OK if the settings are usable, else the code of the first invalid field. If `message`
 *  is not NULL, up to `message_size` bytes of a description are written (NUL-terminated). */
CBMPC_API cbmpc_status cbmpc_validate_settings(const cbmpc_settings* settings, char* message,
                                               size_t message_size);

/** Makes a controller. On failure *out is NULL and the status says why; if `message` is not
 *  NULL, the reason is written there as for cbmpc_validate_settings(). */
CBMPC_API cbmpc_status cbmpc_create(const cbmpc_settings* settings, cbmpc_controller** out,
                                    char* message, size_t message_size);

/** Frees the controller. NULL is a no-op. */
CBMPC_API void cbmpc_destroy(cbmpc_controller* controller);

/** Forgets the history and the warm start (walker at rest). */
CBMPC_API cbmpc_status cbmpc_reset(cbmpc_controller* controller);

/** One control period. See the file comment for invalid input. */
CBMPC_API cbmpc_status cbmpc_step(cbmpc_controller* controller, const cbmpc_step_input* input);

/** Solves one explicit OCP; the handle's history and warm start are untouched. */
CBMPC_API cbmpc_status cbmpc_solve_problem(cbmpc_controller* controller,
                                           const cbmpc_problem* problem);

/** Why the last step or solve braked, or a note on it ("" when there is nothing to say); valid
 *  until the next call on the handle. Never NULL. */
CBMPC_API const char* cbmpc_step_message(const cbmpc_controller* controller);

/** The handle's message for its last failed call ("" if the last call succeeded). */
CBMPC_API const char* cbmpc_last_error(const cbmpc_controller* controller);

CBMPC_API cbmpc_status cbmpc_get_step_info(const cbmpc_controller* controller,
                                           cbmpc_step_info* info);
/** 3 doubles. */
CBMPC_API cbmpc_status cbmpc_get_command(const cbmpc_controller* controller, double* command);
/** 3 * N doubles: u_0 .. u_{N-1} (the braking profile on a fallback). */
CBMPC_API cbmpc_status cbmpc_get_plan(const cbmpc_controller* controller, double* inputs,
                                      size_t length);
/** 3 * (N + 1) doubles: predicted x_0 .. x_N. */
CBMPC_API cbmpc_status cbmpc_get_predicted_states(const cbmpc_controller* controller,
                                                  double* states, size_t length);
/** 3 * (N + 1) doubles: admittance reference x_ref_0 .. x_ref_N. */
CBMPC_API cbmpc_status cbmpc_get_reference(const cbmpc_controller* controller, double* states,
                                           size_t length);
/** N doubles: s_0 .. s_{N-1}. */
CBMPC_API cbmpc_status cbmpc_get_slack(const cbmpc_controller* controller, double* slack,
                                       size_t length);
/** N * n_points ints: faces[k * n_points + i] = argmax face (0 front, 1 back, 2 left,
 *  3 right) of point i at predicted step k. */
CBMPC_API cbmpc_status cbmpc_get_active_faces(const cbmpc_controller* controller, int* faces,
                                              size_t length);

#ifdef __cplusplus
}
#endif

#endif /* IWANDER_CBMPC_CBMPC_H */
