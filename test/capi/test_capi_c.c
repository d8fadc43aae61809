/*
 * test_capi_c.c: the C API from a C99 program, and the README's C example.
 *
 * Compiled as C (-std=c99 -Wall -Wextra -Wpedantic -Werror) against libcbmpc, so it also
 * proves that cbmpc.h is a C header. main() below is the example: defaults, create, one
 * control period per sensor sample, destroy. The check_* functions after it hold the
 * expectations; each prints why it failed and returns non-zero.
 */
#include <iwander_cbmpc/cbmpc.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Wall ahead of the front face: WALL_POINTS points across the full width of the footprint. */
#define WALL_POINTS 9
#define WALL_GAP 0.2    /* [m] from the front face */
#define LOOP_STEPS 40   /* 4 s at T = 0.1 s: the CBF leaves ~ WALL_GAP * exp(-4) of the gap */
#define PUSH_FORCE 20.0 /* [N] forward: 1 m/s steady state of the default admittance */

static cbmpc_status control_period(cbmpc_controller* walker, const double wrench[3],
                                   const double velocity[3], const double* points,
                                   size_t n_points, cbmpc_step_info* info);
static int check_version(void);
static int check_default_settings(const cbmpc_settings* s);
static int check_abi(void);
static int check_free_push(cbmpc_controller* walker);
static int check_wall(cbmpc_controller* walker, const cbmpc_settings* s);
static int check_getters(cbmpc_controller* walker, const cbmpc_settings* s);
static int check_strings(void);

int main(void) {
  cbmpc_settings settings;
  cbmpc_controller* walker = NULL;
  char message[256] = "";
  int failed;

  if (check_version() != 0) return 1;

  /* Start from the paper's Table II values and change only what the application needs. */
  if (cbmpc_default_settings(&settings, sizeof settings) != CBMPC_OK) return 1;
  if (check_default_settings(&settings) != 0) return 1;
  if (check_abi() != 0) return 1;
  /* A test checks behaviour, not timing: a loaded CI machine must not hit the 50 ms budget. */
  settings.max_solve_time = 0.5;

  /* Every allocation happens here; on failure `message` names the offending field. */
  if (cbmpc_create(&settings, &walker, message, sizeof message) != CBMPC_OK) {
    fprintf(stderr, "test_capi_c: FAILED cbmpc_create: %s\n", message);
    return 1;
  }

  /* Control periods (see control_period()): a free push, then the same push toward a wall. */
  failed = check_free_push(walker) || check_wall(walker, &settings) ||
           check_getters(walker, &settings);

  cbmpc_destroy(walker);
  cbmpc_destroy(NULL); /* documented no-op: a crash here fails the test */

  failed = failed || check_strings();
  if (!failed) printf("test_capi_c: all checks passed\n");
  return failed ? 1 : 0;
}

/* One control period as an application writes it: measurements in, command out. The returned
 * status is the call's; info->outcome says whether the command is an optimal plan or braking. */
static cbmpc_status control_period(cbmpc_controller* walker, const double wrench[3],
                                   const double velocity[3], const double* points,
                                   size_t n_points, cbmpc_step_info* info) {
  cbmpc_step_input input;
  cbmpc_status status;
  memcpy(input.wrench, wrench, sizeof input.wrench);
  memcpy(input.velocity, velocity, sizeof input.velocity);
  input.points = points; /* borrowed for the call only */
  input.n_points = n_points;
  status = cbmpc_step(walker, &input);
  if (status != CBMPC_OK) {
    fprintf(stderr, "cbmpc_step: %s: %s\n", cbmpc_status_string(status),
            cbmpc_last_error(walker));
  }
  /* Even a failed step leaves a safe command (the braking profile): always send info->command. */
  if (cbmpc_get_step_info(walker, info) != CBMPC_OK) memset(info, 0, sizeof *info);
  return status;
}

/* ---- checks ------------------------------------------------------------------------------ */

/* The first failed check prints where and why, and makes its function return 1. */
#define CHECK(cond, ...)                                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      fprintf(stderr, "test_capi_c: FAILED %s:%d: ", __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                                        \
      fputc('\n', stderr);                                                 \
      return 1;                                                            \
    }                                                                      \
  } while (0)

static int check_version(void) {
  const char* version = cbmpc_version();
  char major[16];
  CHECK(version != NULL && version[0] != '\0', "cbmpc_version() is NULL or empty");
  /* A library of another major version is ABI-incompatible with this header. */
  sprintf(major, "%d.", CBMPC_VERSION_MAJOR);
  CHECK(strncmp(version, major, strlen(major)) == 0,
        "cbmpc_version() = \"%s\" does not start with the header's major \"%s\"", version, major);
  return 0;
}

static int check_vec3(const char* name, const double got[3], double x, double y, double z) {
  /* The defaults are the same decimal literals as here, so they must match exactly. */
  CHECK(got[0] == x && got[1] == y && got[2] == z, "%s = (%g, %g, %g), expected (%g, %g, %g)",
        name, got[0], got[1], got[2], x, y, z);
  return 0;
}

static int check_scalar(const char* name, double got, double expected) {
  CHECK(got == expected, "%s = %g, expected %g", name, got, expected);
  return 0;
}

/* Paper Table II, plus the header's documented values for what the paper does not give. */
static int check_default_settings(const cbmpc_settings* s) {
  char message[256] = "";
  CHECK(s->struct_size == sizeof *s, "struct_size = %lu, expected sizeof(cbmpc_settings) = %lu",
        (unsigned long)s->struct_size, (unsigned long)sizeof *s);
  return check_vec3("admittance_mass", s->admittance_mass, 20.0, 20.0, 20.0) ||
         check_vec3("admittance_damping", s->admittance_damping, 20.0, 20.0, 20.0) ||
         check_scalar("footprint_half_length", s->footprint_half_length, 0.45) ||
         check_scalar("footprint_half_width", s->footprint_half_width, 0.40) ||
         check_scalar("horizon_steps", s->horizon_steps, 20) ||
         check_scalar("step_time", s->step_time, 0.1) ||
         check_vec3("weight_tracking", s->weight_tracking, 15.0, 15.0, 45.0) ||
         check_vec3("weight_effort", s->weight_effort, 25.0, 25.0, 50.0) ||
         check_vec3("weight_jerk", s->weight_jerk, 0.1, 0.1, 0.3) ||
         check_scalar("cbf_rate", s->cbf_rate, 1.0) ||
         check_vec3("input_limit", s->input_limit, 1.0, 1.0, 1.5) ||
         check_scalar("slack_weight_linear", s->slack_weight_linear, 1e4) ||
         check_scalar("slack_weight_quadratic", s->slack_weight_quadratic, 1e4) ||
         check_scalar("max_obstacles", s->max_obstacles, 20) ||
         check_scalar("safety_margin", s->safety_margin, 0.01) ||
         check_scalar("row_face", s->row_face, CBMPC_ROW_FACE_LARGEST_ROW) ||
         check_scalar("corner_face_margin", s->corner_face_margin, 0.02) ||
         check_scalar("near_end_beam_angle", s->near_end_beam_angle, 0.2618) ||
         check_scalar("effort_term", s->effort_term, CBMPC_PENALTY_REFERENCE_DEVIATION) ||
         check_scalar("jerk_term", s->jerk_term, CBMPC_PENALTY_REFERENCE_DEVIATION) ||
         check_scalar("yaw_band", s->yaw_band, 1e-5) ||
         check_scalar("inner_constraint_tolerance", s->inner_constraint_tolerance, 1e-8) ||
         check_scalar("constraint_backoff", s->constraint_backoff, 1e-7) ||
         check_scalar("feasibility_tolerance", s->feasibility_tolerance, 1e-6) ||
         check_scalar("relative_cost_tolerance", s->relative_cost_tolerance, 5e-8) ||
         check_scalar("max_inner_iterations", s->max_inner_iterations, 200) ||
         check_scalar("max_outer_iterations", s->max_outer_iterations, 16) ||
         check_scalar("max_solve_time", s->max_solve_time, 0.05) ||
         check_scalar("working_set_margin", s->working_set_margin, 0.05) ||
         check_scalar("bound_activation_ratio", s->bound_activation_ratio, 0.95) ||
         check_vec3("braking_deceleration", s->braking_deceleration, 1.0, 1.0, 2.0) ||
         check_vec3("braking_jerk", s->braking_jerk, 4.0, 4.0, 8.0) ||
         check_scalar("cbmpc_validate_settings(defaults)",
                       cbmpc_validate_settings(s, message, sizeof message), CBMPC_OK);
}

/* The ABI guard: a struct_size this library does not know is refused before anything is read
 * or written (cbmpc.h, ABI policy). */
static int check_abi(void) {
  cbmpc_settings s, sentinel;
  cbmpc_controller* walker = (cbmpc_controller*)&s; /* must be overwritten with NULL */
  char message[256] = "";
  cbmpc_status status;
  memset(&s, 0xA5, sizeof s);
  memset(&sentinel, 0xA5, sizeof sentinel);
  status = cbmpc_default_settings(&s, sizeof s - 1);
  CHECK(status == CBMPC_ERROR_ABI_MISMATCH, "cbmpc_default_settings(sizeof - 1) = %d, expected %d",
        (int)status, (int)CBMPC_ERROR_ABI_MISMATCH);
  CHECK(memcmp(&s, &sentinel, sizeof s) == 0, "cbmpc_default_settings(sizeof - 1) wrote");
  status = cbmpc_default_settings(&s, sizeof s + sizeof(double));
  CHECK(status == CBMPC_ERROR_ABI_MISMATCH, "cbmpc_default_settings(sizeof + 8) = %d",
        (int)status);
  CHECK(memcmp(&s, &sentinel, sizeof s) == 0, "cbmpc_default_settings(sizeof + 8) wrote");
  CHECK(cbmpc_default_settings(NULL, sizeof s) == CBMPC_ERROR_NULL_ARGUMENT,
        "cbmpc_default_settings(NULL) not refused");

  CHECK(cbmpc_default_settings(&s, sizeof s) == CBMPC_OK, "cbmpc_default_settings failed");
  s.struct_size = sizeof s - sizeof(double);
  status = cbmpc_validate_settings(&s, message, sizeof message);
  CHECK(status == CBMPC_ERROR_ABI_MISMATCH, "validate with a wrong struct_size = %d", (int)status);
  CHECK(strstr(message, "struct_size") != NULL, "message \"%s\" does not name struct_size",
        message);
  message[0] = '\0';
  status = cbmpc_create(&s, &walker, message, sizeof message);
  CHECK(status == CBMPC_ERROR_ABI_MISMATCH, "create with a wrong struct_size = %d", (int)status);
  CHECK(walker == NULL, "a refused create left *out non-NULL");
  CHECK(strstr(message, "struct_size") != NULL, "create message \"%s\" does not name struct_size",
        message);

  /* Any invalid value is the one code CBMPC_ERROR_INVALID_SETTING; the message names the field. */
  CHECK(cbmpc_default_settings(&s, sizeof s) == CBMPC_OK, "cbmpc_default_settings failed");
  s.cbf_rate = -1.0;
  status = cbmpc_validate_settings(&s, message, sizeof message);
  CHECK(status == CBMPC_ERROR_INVALID_SETTING, "validate with cbf_rate -1 = %d", (int)status);
  CHECK(strstr(message, "cbf_rate") != NULL, "message \"%s\" does not name cbf_rate", message);
  return 0;
}

static int check_free_push(cbmpc_controller* walker) {
  const double push[3] = {PUSH_FORCE, 0.0, 0.0};
  const double rest[3] = {0.0, 0.0, 0.0};
  cbmpc_step_info info;
  CHECK(control_period(walker, push, rest, NULL, 0, &info) == CBMPC_OK, "free push step failed");
  CHECK(info.outcome == CBMPC_OUTCOME_SOLVED, "free push outcome %s, expected solved",
        cbmpc_outcome_string(info.outcome));
  CHECK(info.fallback_reason == CBMPC_FALLBACK_NONE, "free push fallback reason %s",
        cbmpc_fallback_reason_string(info.fallback_reason));
  CHECK(info.command[0] > 1e-3, "free push vx = %g, expected > 0", info.command[0]);
  /* A pure Fx must not turn or side-step the walker. */
  CHECK(fabs(info.command[1]) < 1e-6 && fabs(info.command[2]) < 1e-6,
        "free push vy = %g, omega = %g, expected 0", info.command[1], info.command[2]);
  CHECK(info.intrusions == 0 && info.n_points == 0, "free push: %d intrusions, %lu points",
        info.intrusions, (unsigned long)info.n_points);
  CHECK(isinf(info.min_clearance) && info.min_clearance > 0.0,
        "min_clearance without points = %g, expected +inf", info.min_clearance);
  return 0;
}

/* Closed loop: the walker obeys each command exactly (measured velocity = command) and the
 * static wall is moved by -v T in the robot frame each period (rotation is commanded ~0). */
static int check_wall(cbmpc_controller* walker, const cbmpc_settings* s) {
  const double push[3] = {PUSH_FORCE, 0.0, 0.0};
  double velocity[3] = {0.0, 0.0, 0.0};
  double wall[2 * WALL_POINTS];
  double travelled = 0.0;
  cbmpc_step_info info;
  int i, k;
  CHECK(cbmpc_reset(walker) == CBMPC_OK, "cbmpc_reset failed");
  for (i = 0; i < WALL_POINTS; ++i) {
    wall[2 * i] = s->footprint_half_length + WALL_GAP;
    wall[2 * i + 1] = -s->footprint_half_width + 2.0 * s->footprint_half_width * i /
                                                     (WALL_POINTS - 1);
  }
  for (k = 0; k < LOOP_STEPS; ++k) {
    CHECK(control_period(walker, push, velocity, wall, WALL_POINTS, &info) == CBMPC_OK,
          "wall step %d failed", k);
    CHECK(info.outcome != CBMPC_OUTCOME_FALLBACK, "wall step %d braked: %s", k,
          cbmpc_fallback_reason_string(info.fallback_reason));
    /* min_clearance is of the points now, before this command moves the walker. */
    CHECK(info.min_clearance >= -1e-9, "wall step %d: clearance %g < 0", k, info.min_clearance);
    CHECK(info.command[0] <= 1.0 + 1e-9, "wall step %d: vx = %g above the limit", k,
          info.command[0]);
    memcpy(velocity, info.command, sizeof velocity);
    travelled += velocity[0] * s->step_time;
    for (i = 0; i < WALL_POINTS; ++i) {
      wall[2 * i] -= velocity[0] * s->step_time;
      wall[2 * i + 1] -= velocity[1] * s->step_time;
    }
  }
  /* Unobstructed, the same push settles near 0.39 m/s within 4 s; here the walker creeps. */
  CHECK(info.command[0] < 0.05, "vx = %g after %d steps of pushing at the wall, expected ~0",
        info.command[0], LOOP_STEPS);
  CHECK(travelled > 0.5 * WALL_GAP && travelled < WALL_GAP,
        "walker travelled %g m toward a wall %g m away", travelled, WALL_GAP);
  return 0;
}

/* The getters of the last wall step: lengths as documented, consistent with the step info. */
static int check_getters(cbmpc_controller* walker, const cbmpc_settings* s) {
  enum { N_MAX = 200 };
  const size_t n = (size_t)s->horizon_steps;
  double plan[3 * N_MAX], states[3 * (N_MAX + 1)], reference[3 * (N_MAX + 1)], slack[N_MAX];
  double command[3];
  int faces[N_MAX * WALL_POINTS];
  cbmpc_step_info info;
  size_t k;
  CHECK(n <= N_MAX, "horizon %lu too long for this test", (unsigned long)n);
  CHECK(cbmpc_get_step_info(walker, &info) == CBMPC_OK, "cbmpc_get_step_info failed");
  CHECK(info.horizon_steps == s->horizon_steps, "info.horizon_steps = %d", info.horizon_steps);
  CHECK(info.n_points == WALL_POINTS, "info.n_points = %lu", (unsigned long)info.n_points);
  CHECK(cbmpc_get_command(walker, command) == CBMPC_OK, "cbmpc_get_command failed");
  CHECK(cbmpc_get_plan(walker, plan, 3 * n) == CBMPC_OK, "cbmpc_get_plan(3N) failed");
  CHECK(cbmpc_get_predicted_states(walker, states, 3 * (n + 1)) == CBMPC_OK,
        "cbmpc_get_predicted_states(3(N+1)) failed");
  CHECK(cbmpc_get_reference(walker, reference, 3 * (n + 1)) == CBMPC_OK,
        "cbmpc_get_reference(3(N+1)) failed");
  CHECK(cbmpc_get_slack(walker, slack, n) == CBMPC_OK, "cbmpc_get_slack(N) failed");
  CHECK(cbmpc_get_active_faces(walker, faces, n * WALL_POINTS) == CBMPC_OK,
        "cbmpc_get_active_faces(N n_points) failed");
  for (k = 0; k < 3; ++k) {
    CHECK(command[k] == info.command[k] && plan[k] == command[k],
          "command channel %lu: get_command %g, info %g, plan[0] %g", (unsigned long)k,
          command[k], info.command[k], plan[k]);
    /* Both trajectories start at the current pose, the origin of the start frame. */
    CHECK(states[k] == 0.0 && reference[k] == 0.0, "x_0 channel %lu: state %g, reference %g",
          (unsigned long)k, states[k], reference[k]);
  }
  for (k = 0; k < 3 * n; ++k) CHECK(isfinite(plan[k]), "plan[%lu] not finite", (unsigned long)k);
  for (k = 0; k < 3 * (n + 1); ++k) {
    CHECK(isfinite(states[k]) && isfinite(reference[k]), "state or reference %lu not finite",
          (unsigned long)k);
  }
  /* The wall holds the plan back from the admittance reference, which runs through it. */
  CHECK(reference[3 * n] > states[3 * n] + 0.05, "x_N: reference %g, predicted %g",
        reference[3 * n], states[3 * n]);
  CHECK(states[3 * n] < WALL_GAP, "predicted x_N = %g reaches the wall", states[3 * n]);
  for (k = 0; k < n; ++k) {
    CHECK(slack[k] >= 0.0 && slack[k] <= info.max_slack, "slack[%lu] = %g, max_slack %g",
          (unsigned long)k, slack[k], info.max_slack);
  }
  /* Every wall point lies beyond the front face (and within the side faces' span). */
  for (k = 0; k < n * WALL_POINTS; ++k) {
    CHECK(faces[k] == 0, "faces[%lu] = %d, expected 0 (front)", (unsigned long)k, faces[k]);
  }
  return 0;
}

static int check_strings(void) {
  static const cbmpc_status statuses[] = {
      CBMPC_OK,
      CBMPC_ERROR_NULL_ARGUMENT,
      CBMPC_ERROR_INVALID_INPUT,
      CBMPC_ERROR_TOO_MANY_POINTS,
      CBMPC_ERROR_BUFFER_TOO_SMALL,
      CBMPC_ERROR_OUT_OF_MEMORY,
      CBMPC_ERROR_INTERNAL,
      CBMPC_ERROR_NO_RESULT,
      CBMPC_ERROR_ABI_MISMATCH,
      CBMPC_ERROR_INVALID_SETTING,
  };
  static const cbmpc_outcome outcomes[] = {CBMPC_OUTCOME_SOLVED, CBMPC_OUTCOME_SOLVED_WITH_SLACK,
                                           CBMPC_OUTCOME_FALLBACK};
  static const cbmpc_fallback_reason reasons[] = {
      CBMPC_FALLBACK_NONE,          CBMPC_FALLBACK_INVALID_INPUT, CBMPC_FALLBACK_SOLVER_FAILURE,
      CBMPC_FALLBACK_TIME_LIMIT,    CBMPC_FALLBACK_NON_FINITE,    CBMPC_FALLBACK_RECHECK_FAILED,
  };
  const char* unknown = cbmpc_status_string((cbmpc_status)999);
  size_t i;
  CHECK(unknown != NULL, "cbmpc_status_string(999) is NULL");
  for (i = 0; i < sizeof statuses / sizeof statuses[0]; ++i) {
    const char* text = cbmpc_status_string(statuses[i]);
    CHECK(text != NULL && text[0] != '\0', "cbmpc_status_string(%d) is NULL or empty",
          (int)statuses[i]);
    /* A named code must not fall through to the catch-all text. */
    CHECK(strcmp(text, unknown) != 0, "cbmpc_status_string(%d) = \"%s\"", (int)statuses[i],
          text);
  }
  for (i = 0; i < sizeof outcomes / sizeof outcomes[0]; ++i) {
    const char* text = cbmpc_outcome_string(outcomes[i]);
    CHECK(text != NULL && text[0] != '\0', "cbmpc_outcome_string(%d) is NULL or empty",
          (int)outcomes[i]);
  }
  for (i = 0; i < sizeof reasons / sizeof reasons[0]; ++i) {
    const char* text = cbmpc_fallback_reason_string(reasons[i]);
    CHECK(text != NULL && text[0] != '\0', "cbmpc_fallback_reason_string(%d) is NULL or empty",
          (int)reasons[i]);
  }
  CHECK(cbmpc_outcome_string((cbmpc_outcome)999) != NULL, "cbmpc_outcome_string(999) is NULL");
  CHECK(cbmpc_fallback_reason_string((cbmpc_fallback_reason)999) != NULL,
        "cbmpc_fallback_reason_string(999) is NULL");
  return 0;
}
