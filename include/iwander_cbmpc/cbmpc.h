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
 * ABI policy. The library's SONAME carries CBMPC_VERSION_MAJOR (libcbmpc.so.1): any change of
 * a struct layout, an enum value or a signature bumps it, so a program built against another
 * major version does not load. Within a major version, fields are only appended. The settings
 * struct starts with struct_size, which cbmpc_default_settings() sets to the caller's
 * sizeof(cbmpc_settings); cbmpc_validate_settings() and cbmpc_create() refuse a struct_size
 * this library does not know (CBMPC_ERROR_ABI_MISMATCH) without reading further. The other
 * structs have the layout of the header whose settings created the handle.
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
#define CBMPC_VERSION_MAJOR 1
#define CBMPC_VERSION_MINOR 0
#define CBMPC_VERSION_PATCH 0

typedef struct cbmpc_controller cbmpc_controller;

/** Call status. */
typedef enum cbmpc_status {
  CBMPC_OK = 0,
  CBMPC_ERROR_NULL_ARGUMENT = 1,      /**< a required pointer was NULL */
  CBMPC_ERROR_INVALID_INPUT = 2,      /**< non-finite numbers or inconsistent lengths */
  CBMPC_ERROR_TOO_MANY_POINTS = 3,    /**< more obstacle points than max_obstacles */
  CBMPC_ERROR_BUFFER_TOO_SMALL = 4,   /**< an output array is shorter than required */
  CBMPC_ERROR_OUT_OF_MEMORY = 5,
  CBMPC_ERROR_INTERNAL = 6,           /**< a bug: please report the cbmpc_last_error() text */
  CBMPC_ERROR_NO_RESULT = 7,          /**< a getter was called before any step or solve */
  CBMPC_ERROR_ABI_MISMATCH = 8,       /**< settings.struct_size is not one this library knows */
  CBMPC_ERROR_INVALID_SETTING = 9     /**< a setting outside its range; the message names it */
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

/** Face rule of a CBF row beyond a footprint corner (settings key ocp.row_face). */
typedef enum cbmpc_row_face {
  CBMPC_ROW_FACE_LARGEST_VALUE = 0,  /**< the larger face value (paper Eq. 12b) */
  CBMPC_ROW_FACE_LARGEST_ROW = 1     /**< the separating face with the larger row */
} cbmpc_row_face;

/** What the effort and jerk weights penalise (ocp.effort_term, ocp.jerk_term). */
typedef enum cbmpc_input_penalty {
  CBMPC_PENALTY_ABSOLUTE = 0,            /**< u itself (paper Eq. 3 read literally) */
  CBMPC_PENALTY_REFERENCE_DEVIATION = 1  /**< u - u_ref: free space costs nothing */
} cbmpc_input_penalty;

/** All parameters. Fill with cbmpc_default_settings() and change what you need. Each field is
 *  the core setting named beside it; its unit, safe range, default and meaning are in the
 *  README's settings table (generated from the core's field table, settings_fields.h). Triples
 *  are (x, y, theta) or (vx, vy, omega). */
typedef struct cbmpc_settings {
  size_t struct_size;               /**< sizeof(cbmpc_settings) of the caller's header */
  double admittance_mass[3];        /**< admittance.mass */
  double admittance_damping[3];     /**< admittance.damping */
  double footprint_half_length;     /**< footprint.half_length */
  double footprint_half_width;      /**< footprint.half_width */
  int horizon_steps;                /**< ocp.horizon_steps */
  double step_time;                 /**< ocp.step_s */
  double weight_tracking[3];        /**< ocp.weight_tracking */
  double weight_effort[3];          /**< ocp.weight_effort */
  double weight_jerk[3];            /**< ocp.weight_jerk */
  double cbf_rate;                  /**< ocp.cbf_rate */
  double input_limit[3];            /**< ocp.input_limit */
  double slack_weight_linear;       /**< ocp.slack_weight_linear */
  double slack_weight_quadratic;    /**< ocp.slack_weight_quadratic */
  int max_obstacles;                /**< ocp.max_obstacles */
  double safety_margin;             /**< ocp.safety_margin (cbmpc_step only; cbmpc_solve_problem
                                         solves the exact problem) */
  cbmpc_row_face row_face;          /**< ocp.row_face (cbmpc_step only; cbmpc_solve_problem
                                         uses the paper's) */
  double corner_face_margin;        /**< ocp.corner_face_margin */
  double near_end_beam_angle;       /**< ocp.near_end_beam_angle */
  cbmpc_input_penalty effort_term;  /**< ocp.effort_term (cbmpc_step only; cbmpc_solve_problem
                                         uses the paper's literal terms) */
  cbmpc_input_penalty jerk_term;    /**< ocp.jerk_term (cbmpc_step only) */
  double yaw_band;                  /**< ocp.yaw_band (cbmpc_step only) */
  double inner_constraint_tolerance; /**< solver.inner_constraint_tolerance */
  double constraint_backoff;        /**< solver.constraint_backoff */
  double feasibility_tolerance;     /**< solver.feasibility_tolerance */
  double relative_cost_tolerance;   /**< solver.relative_cost_tolerance */
  int max_inner_iterations;         /**< solver.max_inner_iterations */
  int max_outer_iterations;         /**< solver.max_outer_iterations */
  double max_solve_time;            /**< solver.max_solve_time_s */
  double working_set_margin;        /**< solver.working_set_margin */
  double bound_activation_ratio;    /**< solver.bound_activation_ratio */
  double braking_deceleration[3];   /**< braking.deceleration */
  double braking_jerk[3];           /**< braking.jerk */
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
  int iterations;              /**< SLSQP objective evaluations */
  int inner_solves;            /**< SLSQP runs (working-set updates) */
  int working_rows;            /**< most CBF rows in one SLSQP run */
  double solve_time;           /**< wall-clock of the call [s] */
  int horizon_steps;           /**< N, the length of the plan arrays */
  size_t n_points;             /**< points of the step, the width of the face array */
} cbmpc_step_info;

/** The library's version, "MAJOR.MINOR.PATCH" (may differ from this header's
 *  CBMPC_VERSION_*; the MAJOR of a library that loaded equals the one it was linked against). */
CBMPC_API const char* cbmpc_version(void);

/** A static string naming the status; never NULL. */
CBMPC_API const char* cbmpc_status_string(cbmpc_status status);
CBMPC_API const char* cbmpc_outcome_string(cbmpc_outcome outcome);
CBMPC_API const char* cbmpc_fallback_reason_string(cbmpc_fallback_reason reason);

/** Writes the defaults (paper Table II and the documented values) into every field and
 *  struct_size into settings->struct_size. Pass sizeof(cbmpc_settings): a size this library
 *  does not know returns CBMPC_ERROR_ABI_MISMATCH and writes nothing. */
CBMPC_API cbmpc_status cbmpc_default_settings(cbmpc_settings* settings, size_t struct_size);

/** CBMPC_OK if the settings are usable; CBMPC_ERROR_ABI_MISMATCH for an unknown struct_size;
 *  else CBMPC_ERROR_INVALID_SETTING. If `message` is not NULL, up to `message_size` bytes of a
 *  description naming every invalid field are written (NUL-terminated). */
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
/** N * n_points ints: faces[k * n_points + i] = the face (0 front, 1 back, 2 left, 3 right)
 *  whose CBF row holds point i at predicted step k: the larger face value, or beyond a corner
 *  the face row_face chooses (which may be the smaller one). */
CBMPC_API cbmpc_status cbmpc_get_active_faces(const cbmpc_controller* controller, int* faces,
                                              size_t length);

#ifdef __cplusplus
}
#endif

#endif /* IWANDER_CBMPC_CBMPC_H */
