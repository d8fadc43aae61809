// libFuzzer harness: the C API (cbmpc.h) with random settings and random inputs.
//
// Every field of cbmpc_settings may be overridden with any double or int, NaN, +-Inf, negative
// and huge values included (the enums with any int, struct_size with any size); then a few
// steps (or explicit solves) with random wrench, velocity and obstacle points, and NULL /
// short-buffer / lying-count calls. Asserted (abort = crash):
//  - cbmpc_validate_settings and cbmpc_create agree; create either fails with a status and
//    *out == NULL, or succeeds with a handle; messages are NUL-terminated inside their buffer;
//  - a struct_size other than sizeof(cbmpc_settings) is CBMPC_ERROR_ABI_MISMATCH (message
//    naming struct_size), any other refusal CBMPC_ERROR_INVALID_SETTING with a message;
//  - every command is finite and within input_limit (+ feasibility_tolerance, the re-check's
//    tolerance); a failed step still leaves a finite braking command (outcome FALLBACK) that
//    adds no speed;
//  - calls on a NULL handle or with NULL arguments fail with CBMPC_ERROR_NULL_ARGUMENT;
//  - the getters fill exactly the documented lengths and refuse one element less.
//
// Bounded work per input, so that 10^6 inputs fit in a campaign: valid settings are clamped to
// N <= 40 steps, N_obs <= 64, at most 400 inner and 20 outer iterations and a solve budget of at
// most 1 ms (invalid settings are passed through untouched: they only exercise validation); at
// most 20 points and 4 calls per input.
//
// Input layout (missing bytes read as zero): u64 mask of overridden settings fields (bit i < 32:
// member i of cbmpc_settings after struct_size, in declaration order, see overrideSettings;
// components of a vector field share one bit and get one value each; bit 32: struct_size), then
// one encoded value per overridden number (see Reader::value, Reader::integer, Reader::size),
// then u8 message buffer size (% 96), u8 calls (1 + b % 4), then per call: u8 flags, 3 wrench
// values, 3 velocity values, u8 point count (% 21), 2 values per point (and for a solve,
// 3 (N + 1) reference and 6 history values, ... as below).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string_view>
#include <vector>

#define IWANDER_FUZZ_HARNESS "fuzz_capi"
#include "fuzz_check.h"
#include "iwander_cbmpc/cbmpc.h"

namespace {

using iwander_cbmpc::fuzz::verbose;

constexpr int kMaxHorizon = 40;
constexpr int kMaxObstacles = 64;
constexpr int kMaxInnerIterations = 400;
constexpr int kMaxOuterIterations = 20;
constexpr double kMaxSolveTime = 0.001;  // 2 ms: half the exec/s (294 against 605, one core)
constexpr std::size_t kMaxPoints = 20;
constexpr int kMaxCalls = 4;

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  // A double around `typical`: one tag byte picks a special value, a scaled typical value or
  // all 64 raw bits (every NaN payload, denormals, the extremes).
  double value(double typical) {
    const std::uint8_t tag = u8();
    switch (tag % 16) {
      case 0: return typical;
      case 1: return std::numeric_limits<double>::quiet_NaN();
      case 2: return std::numeric_limits<double>::infinity();
      case 3: return -std::numeric_limits<double>::infinity();
      case 4: return 0.0;
      case 5: return -0.0;
      case 6: return -typical;
      case 7: return std::numeric_limits<double>::max();
      case 8: return -std::numeric_limits<double>::max();
      case 9: return std::numeric_limits<double>::denorm_min();
      case 10: return std::numeric_limits<double>::min();
      case 11: {  // typical * 2^e, e in [-64, 63]
        const int e = static_cast<int>(u8() % 128) - 64;
        return std::ldexp(typical, e);
      }
      case 12: case 13: {  // typical * (a 16-bit fraction in [-8, 8))
        const auto raw = static_cast<std::int16_t>(u8() | (u8() << 8));
        return typical * (static_cast<double>(raw) / 4096.0);
      }
      default: {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
    }
  }
  int integer(int typical) {
    const std::uint8_t tag = u8();
    switch (tag % 8) {
      case 0: return typical;
      case 1: return 0;
      case 2: return -1;
      case 3: return std::numeric_limits<int>::max();
      case 4: return std::numeric_limits<int>::min();
      case 5: return static_cast<int>(u8()) - 16;  // around the small bounds
      case 6: return typical + static_cast<int>(u8()) - 128;
      default: return static_cast<int>(u32());
    }
  }
  // A struct size around `typical` (sizeof(cbmpc_settings)): a header's neighbours, 0, huge.
  std::size_t size(std::size_t typical) {
    const std::uint8_t tag = u8();
    switch (tag % 8) {
      case 0: return typical;
      case 1: return 0;
      case 2: return typical - sizeof(double);  // a header with one field less
      case 3: return typical + sizeof(double);  // one with a field more
      case 4: return SIZE_MAX;
      case 5: return typical - 128 + static_cast<std::size_t>(u8());
      case 6: return typical / 2;
      default: return static_cast<std::size_t>(u64());
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

bool finite3(const double* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

constexpr int kStructSizeBit = 32;
static_assert(sizeof(cbmpc_settings) > 128, "Reader::size subtracts up to 128");

void overrideSettings(Reader& in, cbmpc_settings& s) {
  const std::uint64_t mask = in.u64();
  int bit = 0;
  auto on = [&] { return (mask & (std::uint64_t{1} << bit++)) != 0; };
  auto vec = [&](double* v) {
    if (on()) {
      for (int d = 0; d < 3; ++d) v[d] = in.value(v[d]);
    }
  };
  auto num = [&](double& v) {
    if (on()) v = in.value(v);
  };
  auto integer = [&](int& v) {
    if (on()) v = in.integer(v);
  };
  // An int-sized C enum gets any int, through its bytes: an out-of-range value is never loaded
  // as the enum here (UBSan), the library reads the member as an int.
  auto choice = [&](auto& member) {
    static_assert(sizeof member == sizeof(int), "the C enums are int-sized");
    int v;
    std::memcpy(&v, &member, sizeof v);
    if (on()) v = in.integer(v);
    std::memcpy(&member, &v, sizeof v);
  };
  // Every field of cbmpc_settings after struct_size, in declaration order (32 fields).
  vec(s.admittance_mass);
  vec(s.admittance_damping);
  num(s.footprint_half_length);
  num(s.footprint_half_width);
  integer(s.horizon_steps);
  num(s.step_time);
  vec(s.weight_tracking);
  vec(s.weight_effort);
  vec(s.weight_jerk);
  num(s.cbf_rate);
  vec(s.input_limit);
  num(s.slack_weight_linear);
  num(s.slack_weight_quadratic);
  integer(s.max_obstacles);
  num(s.safety_margin);
  choice(s.row_face);
  num(s.corner_face_margin);
  num(s.near_end_beam_angle);
  choice(s.effort_term);
  choice(s.jerk_term);
  num(s.yaw_band);
  num(s.inner_constraint_tolerance);
  num(s.constraint_backoff);
  num(s.feasibility_tolerance);
  num(s.relative_cost_tolerance);
  integer(s.max_inner_iterations);
  integer(s.max_outer_iterations);
  num(s.max_solve_time);
  num(s.working_set_margin);
  num(s.bound_activation_ratio);
  vec(s.braking_deceleration);
  vec(s.braking_jerk);
  FUZZ_CHECK(bit == kStructSizeBit, "%d settings fields, expected %d", bit, kStructSizeBit);
  if (mask & (std::uint64_t{1} << kStructSizeBit)) s.struct_size = in.size(s.struct_size);
}

// Only valid settings are clamped, to values that are still valid (every lower bound is below
// the caps): invalid ones, INT_MAX and +Inf included, must reach validation as they are.
void boundWork(cbmpc_settings& s) {
  if (cbmpc_validate_settings(&s, nullptr, 0) != CBMPC_OK) return;
  if (s.horizon_steps > kMaxHorizon) s.horizon_steps = kMaxHorizon;
  if (s.max_obstacles > kMaxObstacles) s.max_obstacles = kMaxObstacles;
  if (s.max_inner_iterations > kMaxInnerIterations) s.max_inner_iterations = kMaxInnerIterations;
  if (s.max_outer_iterations > kMaxOuterIterations) s.max_outer_iterations = kMaxOuterIterations;
  if (s.max_solve_time > kMaxSolveTime) s.max_solve_time = kMaxSolveTime;
  FUZZ_CHECK(cbmpc_validate_settings(&s, nullptr, 0) == CBMPC_OK, "bounded settings invalid");
}

void checkMessage(const char* message, std::size_t size) {
  if (size == 0) return;
  FUZZ_CHECK(std::memchr(message, '\0', size) != nullptr, "message not NUL-terminated");
}

void checkNullHandle() {
  cbmpc_step_input input{};
  double buffer[3] = {0, 0, 0};
  int faces[1] = {0};
  cbmpc_step_info info{};
  FUZZ_CHECK(cbmpc_step(nullptr, &input) == CBMPC_ERROR_NULL_ARGUMENT, "step(NULL)");
  FUZZ_CHECK(cbmpc_reset(nullptr) == CBMPC_ERROR_NULL_ARGUMENT, "reset(NULL)");
  FUZZ_CHECK(cbmpc_solve_problem(nullptr, nullptr) == CBMPC_ERROR_NULL_ARGUMENT, "solve(NULL)");
  FUZZ_CHECK(cbmpc_get_step_info(nullptr, &info) == CBMPC_ERROR_NULL_ARGUMENT, "info(NULL)");
  FUZZ_CHECK(cbmpc_get_command(nullptr, buffer) == CBMPC_ERROR_NULL_ARGUMENT, "command(NULL)");
  FUZZ_CHECK(cbmpc_get_plan(nullptr, buffer, 3) == CBMPC_ERROR_NULL_ARGUMENT, "plan(NULL)");
  FUZZ_CHECK(cbmpc_get_predicted_states(nullptr, buffer, 3) == CBMPC_ERROR_NULL_ARGUMENT,
             "states(NULL)");
  FUZZ_CHECK(cbmpc_get_reference(nullptr, buffer, 3) == CBMPC_ERROR_NULL_ARGUMENT,
             "reference(NULL)");
  FUZZ_CHECK(cbmpc_get_slack(nullptr, buffer, 3) == CBMPC_ERROR_NULL_ARGUMENT, "slack(NULL)");
  FUZZ_CHECK(cbmpc_get_active_faces(nullptr, faces, 1) == CBMPC_ERROR_NULL_ARGUMENT,
             "faces(NULL)");
  FUZZ_CHECK(cbmpc_step_message(nullptr) != nullptr, "step_message(NULL)");
  FUZZ_CHECK(cbmpc_last_error(nullptr) != nullptr, "last_error(NULL)");
  FUZZ_CHECK(cbmpc_default_settings(nullptr, sizeof(cbmpc_settings)) == CBMPC_ERROR_NULL_ARGUMENT,
             "defaults(NULL)");
  FUZZ_CHECK(cbmpc_validate_settings(nullptr, nullptr, 0) == CBMPC_ERROR_NULL_ARGUMENT,
             "validate(NULL)");
  cbmpc_destroy(nullptr);
}

// After every call on a live handle: the outputs the C API promises.
void checkOutputs(cbmpc_controller* c, const cbmpc_settings& s, cbmpc_status status,
                  const double* previous, bool is_step) {
  const std::size_t n = static_cast<std::size_t>(s.horizon_steps);
  cbmpc_step_info info{};
  FUZZ_CHECK(cbmpc_get_step_info(c, &info) == CBMPC_OK, "get_step_info after a call");
  double command[3];
  FUZZ_CHECK(cbmpc_get_command(c, command) == CBMPC_OK, "get_command after a call");
  FUZZ_CHECK(finite3(command), "non-finite command %g %g %g (status %d, outcome %d, reason %d)",
             command[0], command[1], command[2], status, info.outcome, info.fallback_reason);
  for (int d = 0; d < 3; ++d) {
    FUZZ_CHECK(command[d] == info.command[d], "command differs from step info");
  }
  FUZZ_CHECK(info.horizon_steps == s.horizon_steps, "horizon %d", info.horizon_steps);
  FUZZ_CHECK(cbmpc_step_message(c) != nullptr, "step_message NULL");
  FUZZ_CHECK(cbmpc_last_error(c) != nullptr, "last_error NULL");
  if (status != CBMPC_OK) {
    FUZZ_CHECK(info.outcome == CBMPC_OUTCOME_FALLBACK, "failed call not braking (outcome %d)",
               info.outcome);
    FUZZ_CHECK(cbmpc_last_error(c)[0] != '\0', "failed call without a last error");
  }
  if (info.outcome != CBMPC_OUTCOME_FALLBACK) {
    FUZZ_CHECK(info.fallback_reason == CBMPC_FALLBACK_NONE, "solved with reason %d",
               info.fallback_reason);
  }
  // Within the box by the re-check's tolerance: every step's command (braking starts from
  // commands that were), and an explicit solve's accepted plan (its braking starts from the
  // caller's history, which may be anywhere). Braking never adds speed.
  const bool accepted = info.outcome != CBMPC_OUTCOME_FALLBACK;
  if (is_step || accepted) {
    for (int d = 0; d < 3; ++d) {
      FUZZ_CHECK(std::abs(command[d]) - s.input_limit[d] <= s.feasibility_tolerance,
                 "command[%d] = %.17g beyond the input limit %.17g", d, command[d],
                 s.input_limit[d]);
      if (is_step && !accepted) {
        FUZZ_CHECK(std::abs(command[d]) <= std::abs(previous[d]),
                   "braking added speed on channel %d: %.17g after %.17g", d, command[d],
                   previous[d]);
      }
    }
  }

  // Getters: the exact length works, one less is refused, NULL is refused.
  std::vector<double> states(3 * (n + 1));
  FUZZ_CHECK(cbmpc_get_plan(c, states.data(), 3 * n) == CBMPC_OK, "get_plan");
  for (std::size_t k = 0; k < 3 * n; ++k) {
    FUZZ_CHECK(std::isfinite(states[k]), "plan not finite");
    if (accepted) {
      FUZZ_CHECK(std::abs(states[k]) - s.input_limit[k % 3] <= s.feasibility_tolerance,
                 "accepted plan input %zu = %.17g beyond the input limit", k, states[k]);
    }
  }
  FUZZ_CHECK(states[0] == command[0] && states[1] == command[1] && states[2] == command[2],
             "plan[0] is not the command");
  FUZZ_CHECK(cbmpc_get_plan(c, states.data(), 3 * n - 1) == CBMPC_ERROR_BUFFER_TOO_SMALL,
             "get_plan short");
  FUZZ_CHECK(cbmpc_get_plan(c, nullptr, 3 * n) == CBMPC_ERROR_NULL_ARGUMENT, "get_plan NULL");
  FUZZ_CHECK(cbmpc_get_predicted_states(c, states.data(), states.size()) == CBMPC_OK,
             "get_predicted_states");
  // A step's prediction starts from commands within the limits. (An explicit solve's braking
  // starts from the caller's history: from u_{-1} = DBL_MAX the braking prediction overflows,
  // while its command stays finite.)
  if (is_step) {
    for (double v : states) FUZZ_CHECK(std::isfinite(v), "predicted state not finite");
  }
  FUZZ_CHECK(cbmpc_get_predicted_states(c, states.data(), states.size() - 1) ==
                 CBMPC_ERROR_BUFFER_TOO_SMALL,
             "get_predicted_states short");
  FUZZ_CHECK(cbmpc_get_reference(c, states.data(), states.size()) == CBMPC_OK, "get_reference");
  std::vector<double> slack(n);
  FUZZ_CHECK(cbmpc_get_slack(c, slack.data(), n) == CBMPC_OK, "get_slack");
  FUZZ_CHECK(cbmpc_get_slack(c, slack.data(), n - 1) == CBMPC_ERROR_BUFFER_TOO_SMALL,
             "get_slack short");
  for (double v : slack) FUZZ_CHECK(std::isfinite(v) && v >= 0.0, "slack %g", v);
  std::vector<int> faces(n * info.n_points + 1);
  FUZZ_CHECK(cbmpc_get_active_faces(c, faces.data(), n * info.n_points) == CBMPC_OK,
             "get_active_faces");
  for (std::size_t i = 0; i < n * info.n_points; ++i) {
    FUZZ_CHECK(faces[i] >= 0 && faces[i] < 4, "face %d", faces[i]);
  }
  if (info.n_points > 0) {
    FUZZ_CHECK(cbmpc_get_active_faces(c, faces.data(), n * info.n_points - 1) ==
                   CBMPC_ERROR_BUFFER_TOO_SMALL,
               "get_active_faces short");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in(data, size);
  checkNullHandle();

  cbmpc_settings s;
  FUZZ_CHECK(cbmpc_default_settings(&s, sizeof s) == CBMPC_OK, "defaults");
  FUZZ_CHECK(s.struct_size == sizeof s, "defaults: struct_size %zu", s.struct_size);
  overrideSettings(in, s);
  boundWork(s);

  // The status says what is wrong, and a full message names it.
  {
    char full[2048];
    const cbmpc_status status = cbmpc_validate_settings(&s, full, sizeof full);
    checkMessage(full, sizeof full);
    if (s.struct_size != sizeof(cbmpc_settings)) {
      FUZZ_CHECK(status == CBMPC_ERROR_ABI_MISMATCH, "struct_size %zu: validate %d",
                 s.struct_size, status);
      FUZZ_CHECK(std::strstr(full, "struct_size") != nullptr, "ABI message \"%s\"", full);
    } else {
      FUZZ_CHECK(status == CBMPC_OK || status == CBMPC_ERROR_INVALID_SETTING, "validate %d",
                 status);
      FUZZ_CHECK((status == CBMPC_OK) == (full[0] == '\0'), "validate %d, message \"%s\"",
                 status, full);
    }
  }

  // A message buffer of random size (0 included) for validate and create.
  const std::size_t message_size = in.u8() % 96;
  char validate_message[96];
  char create_message[96];
  std::memset(validate_message, 'x', sizeof validate_message);
  std::memset(create_message, 'x', sizeof create_message);
  const cbmpc_status valid =
      cbmpc_validate_settings(&s, message_size ? validate_message : nullptr, message_size);
  checkMessage(validate_message, message_size);

  FUZZ_CHECK(cbmpc_create(&s, nullptr, nullptr, 0) == CBMPC_ERROR_NULL_ARGUMENT, "create out NULL");
  cbmpc_controller* c = reinterpret_cast<cbmpc_controller*>(&s);  // must be overwritten
  FUZZ_CHECK(cbmpc_create(nullptr, &c, nullptr, 0) == CBMPC_ERROR_NULL_ARGUMENT && c == nullptr,
             "create settings NULL");
  const cbmpc_status created = cbmpc_create(&s, &c, create_message, message_size);
  if (verbose()) {
    std::fprintf(stderr, "create: %s (N %d, N_obs %d)\n", cbmpc_status_string(created),
                 s.horizon_steps, s.max_obstacles);
  }
  checkMessage(create_message, message_size);
  if (created != CBMPC_OK) {
    FUZZ_CHECK(c == nullptr, "failed create left a handle (status %d)", created);
    // Invalid settings: the same code as validation (out of memory would be the exception).
    FUZZ_CHECK(created == valid || created == CBMPC_ERROR_OUT_OF_MEMORY,
               "create %d, validate %d", created, valid);
    FUZZ_CHECK(valid != CBMPC_OK || created == CBMPC_ERROR_OUT_OF_MEMORY,
               "valid settings but create failed with %d", created);
    if (message_size > 1) {
      FUZZ_CHECK(create_message[0] != '\0', "failed create without a message");
    }
    return 0;
  }
  FUZZ_CHECK(c != nullptr, "create OK without a handle");
  FUZZ_CHECK(valid == CBMPC_OK, "create OK, validate %d", valid);

  // Before any step the getters say so.
  double command[3] = {0, 0, 0};
  FUZZ_CHECK(cbmpc_get_command(c, command) == CBMPC_ERROR_NO_RESULT, "command before a step");

  const std::size_t n = static_cast<std::size_t>(s.horizon_steps);
  const auto max_obstacles = static_cast<std::size_t>(s.max_obstacles);
  double previous[3] = {0.0, 0.0, 0.0};  // the last command step() produced
  const int calls = 1 + in.u8() % kMaxCalls;
  std::vector<double> points(2 * kMaxPoints);
  for (int call = 0; call < calls; ++call) {
    const std::uint8_t flags = in.u8();
    cbmpc_step_input input{};
    for (int d = 0; d < 3; ++d) input.wrench[d] = in.value(d < 2 ? 40.0 : 10.0);
    for (int d = 0; d < 3; ++d) input.velocity[d] = in.value(0.5);
    const std::size_t n_points = in.u8() % (kMaxPoints + 1);
    for (std::size_t i = 0; i < 2 * n_points; ++i) points[i] = in.value(i % 2 ? 0.6 : 0.7);
    input.points = n_points ? points.data() : nullptr;
    input.n_points = n_points;

    if (flags & 1) {
      FUZZ_CHECK(cbmpc_reset(c) == CBMPC_OK, "reset");
      FUZZ_CHECK(cbmpc_get_command(c, command) == CBMPC_ERROR_NO_RESULT, "command after reset");
      previous[0] = previous[1] = previous[2] = 0.0;
    }
    cbmpc_status status;
    bool is_step = true;
    switch ((flags >> 1) % 8) {
      case 1:  // NULL input: refused, and the handle brakes
        status = cbmpc_step(c, nullptr);
        FUZZ_CHECK(status == CBMPC_ERROR_NULL_ARGUMENT, "step(c, NULL) = %d", status);
        break;
      case 2:  // points NULL with a count
        input.points = nullptr;
        input.n_points = n_points + 1;
        status = cbmpc_step(c, &input);
        FUZZ_CHECK(status == CBMPC_ERROR_NULL_ARGUMENT ||
                       (input.n_points > max_obstacles && status == CBMPC_ERROR_TOO_MANY_POINTS),
                   "NULL points = %d", status);
        break;
      case 3: {  // a count beyond max_obstacles over a short array: must not be read
        input.n_points = (flags & 64) ? SIZE_MAX : max_obstacles + 1;
        if (input.points == nullptr) input.points = points.data();
        status = cbmpc_step(c, &input);
        FUZZ_CHECK(status == CBMPC_ERROR_TOO_MANY_POINTS, "too many points = %d", status);
        break;
      }
      case 4: {  // an explicit OCP: reference, history, warm start
        is_step = false;
        std::vector<double> reference(3 * (n + 1));
        for (double& v : reference) v = in.value(0.3);
        std::vector<double> warm(3 * n);
        for (double& v : warm) v = in.value(0.5);
        cbmpc_problem problem{};
        problem.reference = reference.data();
        for (int d = 0; d < 3; ++d) problem.previous_input[d] = in.value(0.5);
        for (int d = 0; d < 3; ++d) problem.previous_input2[d] = in.value(0.5);
        problem.warm_start = (flags & 64) ? warm.data() : nullptr;
        problem.points = input.points;
        problem.n_points = n_points;
        status = cbmpc_solve_problem(c, &problem);
        FUZZ_CHECK(status == CBMPC_OK || status == CBMPC_ERROR_INVALID_INPUT ||
                       status == CBMPC_ERROR_TOO_MANY_POINTS,
                   "solve_problem = %d", status);
        if (status == CBMPC_ERROR_TOO_MANY_POINTS ||
            (status == CBMPC_ERROR_INVALID_INPUT && (flags & 64) &&
             std::string_view(cbmpc_last_error(c)).find("warm start") == 0)) {
          // Refused before solving: the handle keeps its last result (if any).
          FUZZ_CHECK(cbmpc_last_error(c)[0] != '\0', "refused solve without a last error");
          continue;
        }
        break;
      }
      default:
        status = cbmpc_step(c, &input);
        FUZZ_CHECK(status == CBMPC_OK || status == CBMPC_ERROR_INVALID_INPUT ||
                       status == CBMPC_ERROR_TOO_MANY_POINTS,
                   "step = %d", status);
        if (n_points > max_obstacles) {
          FUZZ_CHECK(status == CBMPC_ERROR_TOO_MANY_POINTS, "%zu > %zu points = %d", n_points,
                     max_obstacles, status);
        }
        if (n_points <= max_obstacles) {
          bool finite = finite3(input.wrench) && finite3(input.velocity);
          for (std::size_t i = 0; i < 2 * n_points; ++i) finite = finite && std::isfinite(points[i]);
          FUZZ_CHECK(finite || status == CBMPC_ERROR_INVALID_INPUT, "non-finite input = %d",
                     status);
        }
        break;
    }
    if (verbose()) {
      cbmpc_step_info info{};
      cbmpc_get_step_info(c, &info);
      std::fprintf(stderr, "call %d (%s, %zu points): %s, %s (%s), command %g %g %g, %.2f ms\n",
                   call, is_step ? "step" : "solve", input.n_points, cbmpc_status_string(status),
                   cbmpc_outcome_string(info.outcome),
                   cbmpc_fallback_reason_string(info.fallback_reason), info.command[0],
                   info.command[1], info.command[2], 1e3 * info.solve_time);
    }
    checkOutputs(c, s, status, previous, is_step);
    if (is_step) {
      FUZZ_CHECK(cbmpc_get_command(c, previous) == CBMPC_OK, "get_command");
    }
  }
  cbmpc_destroy(c);
  return 0;
}
