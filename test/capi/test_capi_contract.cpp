// The contracts of the C API (cbmpc.h), one test per promise the header makes: defaults fill
// every field, a struct_size of another header is refused (the ABI guard), an invalid setting
// is CBMPC_ERROR_INVALID_SETTING with a message naming every invalid field, NULL and short
// buffers are refused, invalid input brakes, solve_problem leaves the history alone, reset
// returns to rest, a point inside the footprint is never driven deeper, and nothing allocates
// after cbmpc_create(). The library is used through its public header only; the core's field
// table (settings_fields.h) is read to check that the C struct covers every core setting.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <iomanip>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>

#include "iwander_cbmpc/cbmpc.h"
#include "iwander_cbmpc/core/settings_fields.h"

// cbmpc.h promises that every allocation happens in cbmpc_create(). The library's C++ code
// allocates through the global operator new, which this executable replaces (the dynamic linker
// binds the library's calls to it), so a test can count what a call allocates. C allocations
// inside NLopt go through malloc and are not counted.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load()) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPush = 20.0;  // [N] forward push: 1 m/s steady state of the default admittance

using Handle = std::unique_ptr<cbmpc_controller, decltype(&cbmpc_destroy)>;

cbmpc_settings defaults() {
  cbmpc_settings s;
  EXPECT_EQ(cbmpc_default_settings(&s, sizeof s), CBMPC_OK);
  return s;
}

// The defaults with a generous solve budget: these tests check behaviour, not timing, and a
// loaded CI machine must not turn a solve into a time-limit fallback (which would break the
// 1e-12 comparisons between handles).
cbmpc_settings testSettings() {
  cbmpc_settings s = defaults();
  s.max_solve_time = 1.0;
  return s;
}

Handle create(const cbmpc_settings& s = testSettings()) {
  cbmpc_controller* c = nullptr;
  char message[512] = "";
  const cbmpc_status status = cbmpc_create(&s, &c, message, sizeof message);
  EXPECT_EQ(status, CBMPC_OK) << message;
  EXPECT_NE(c, nullptr);
  return Handle(c, &cbmpc_destroy);
}

cbmpc_step_input stepInput(double fx, const double velocity[3] = nullptr,
                           const std::vector<double>& points = {}) {
  cbmpc_step_input in;
  in.wrench[0] = fx;
  in.wrench[1] = 0.0;
  in.wrench[2] = 0.0;
  for (int d = 0; d < 3; ++d) in.velocity[d] = velocity ? velocity[d] : 0.0;
  in.points = points.empty() ? nullptr : points.data();
  in.n_points = points.size() / 2;
  return in;
}

cbmpc_step_info info(const cbmpc_controller* c) {
  cbmpc_step_info i;
  std::memset(&i, 0, sizeof i);
  EXPECT_EQ(cbmpc_get_step_info(c, &i), CBMPC_OK);
  return i;
}

std::vector<double> plan(const cbmpc_controller* c, int n) {
  std::vector<double> u(3 * static_cast<std::size_t>(n), kNaN);
  EXPECT_EQ(cbmpc_get_plan(c, u.data(), u.size()), CBMPC_OK);
  return u;
}

// Closed loop with perfect tracking (measured velocity = last command): returns the last command.
std::vector<double> driveForward(cbmpc_controller* c, int steps) {
  double velocity[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < steps; ++k) {
    const cbmpc_step_input in = stepInput(kPush, velocity);
    EXPECT_EQ(cbmpc_step(c, &in), CBMPC_OK) << cbmpc_last_error(c);
    EXPECT_EQ(cbmpc_get_command(c, velocity), CBMPC_OK);
  }
  return {velocity[0], velocity[1], velocity[2]};
}

// ---- the settings fields, as the header declares them -----------------------------------------

// The range a field is documented with, written here by hand; CapiSettingsFields checks it
// against the core's field table, and the invalid values below come from both.
enum class Kind {
  kPositive,     // (0, inf)
  kNonNegative,  // [0, inf)
  kRatio,        // (0, 1]
  kBounded,      // [0, upper]
  kFinite,       // (-inf, inf)
  kInt,          // [lo, hi], an int (the C enums too: they are int-sized)
};

struct Field {
  const char* name;      // the C field name, which the error message must mention
  const char* core_key;  // the core setting it is (settings_fields.h), also in the message
  std::size_t offset;
  std::size_t bytes;     // sizeof the member
  bool is_int;
  int count;             // 1 or 3 elements
  Kind kind;
  double upper = 0.0;    // kBounded: the upper bound
  int lo = 0, hi = 0;    // documented range of an int field
};

#define CBMPC_DOUBLE_FIELD(field, key, n, kind)                                                \
  Field{#field, key, offsetof(cbmpc_settings, field), sizeof(cbmpc_settings::field), false, n, \
        Kind::kind}
#define CBMPC_BOUNDED_FIELD(field, key, upper)                                                 \
  Field{#field, key, offsetof(cbmpc_settings, field), sizeof(cbmpc_settings::field), false, 1, \
        Kind::kBounded, upper}
#define CBMPC_INT_FIELD(field, key, lo, hi)                                                   \
  Field{#field, key, offsetof(cbmpc_settings, field), sizeof(cbmpc_settings::field), true, 1, \
        Kind::kInt, 0.0, lo, hi}

const double kQuarterTurn = std::atan(1.0);  // pi/4

// Header order after struct_size; the layout test below proves no field is missing.
const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
      CBMPC_DOUBLE_FIELD(admittance_mass, "admittance.mass", 3, kPositive),
      CBMPC_DOUBLE_FIELD(admittance_damping, "admittance.damping", 3, kPositive),
      CBMPC_DOUBLE_FIELD(footprint_half_length, "footprint.half_length", 1, kPositive),
      CBMPC_DOUBLE_FIELD(footprint_half_width, "footprint.half_width", 1, kPositive),
      CBMPC_INT_FIELD(horizon_steps, "ocp.horizon_steps", 2, 200),
      CBMPC_DOUBLE_FIELD(step_time, "ocp.step_s", 1, kPositive),
      CBMPC_DOUBLE_FIELD(weight_tracking, "ocp.weight_tracking", 3, kPositive),
      CBMPC_DOUBLE_FIELD(weight_effort, "ocp.weight_effort", 3, kPositive),
      CBMPC_DOUBLE_FIELD(weight_jerk, "ocp.weight_jerk", 3, kNonNegative),
      CBMPC_DOUBLE_FIELD(cbf_rate, "ocp.cbf_rate", 1, kPositive),
      CBMPC_DOUBLE_FIELD(input_limit, "ocp.input_limit", 3, kPositive),
      CBMPC_DOUBLE_FIELD(slack_weight_linear, "ocp.slack_weight_linear", 1, kNonNegative),
      CBMPC_DOUBLE_FIELD(slack_weight_quadratic, "ocp.slack_weight_quadratic", 1, kPositive),
      CBMPC_INT_FIELD(max_obstacles, "ocp.max_obstacles", 0, 1000),
      CBMPC_DOUBLE_FIELD(safety_margin, "ocp.safety_margin", 1, kNonNegative),
      CBMPC_INT_FIELD(row_face, "ocp.row_face", 0, 1),
      CBMPC_DOUBLE_FIELD(corner_face_margin, "ocp.corner_face_margin", 1, kNonNegative),
      CBMPC_BOUNDED_FIELD(near_end_beam_angle, "ocp.near_end_beam_angle", kQuarterTurn),
      CBMPC_INT_FIELD(effort_term, "ocp.effort_term", 0, 1),
      CBMPC_INT_FIELD(jerk_term, "ocp.jerk_term", 0, 1),
      CBMPC_DOUBLE_FIELD(yaw_band, "ocp.yaw_band", 1, kFinite),
      CBMPC_DOUBLE_FIELD(inner_constraint_tolerance, "solver.inner_constraint_tolerance", 1,
                         kPositive),
      CBMPC_BOUNDED_FIELD(constraint_backoff, "solver.constraint_backoff", 0.1),
      CBMPC_DOUBLE_FIELD(feasibility_tolerance, "solver.feasibility_tolerance", 1, kPositive),
      CBMPC_DOUBLE_FIELD(relative_cost_tolerance, "solver.relative_cost_tolerance", 1,
                         kPositive),
      CBMPC_INT_FIELD(max_inner_iterations, "solver.max_inner_iterations", 1, 100000),
      CBMPC_INT_FIELD(max_outer_iterations, "solver.max_outer_iterations", 1, 1000),
      CBMPC_DOUBLE_FIELD(max_solve_time, "solver.max_solve_time_s", 1, kPositive),
      CBMPC_DOUBLE_FIELD(working_set_margin, "solver.working_set_margin", 1, kNonNegative),
      CBMPC_DOUBLE_FIELD(bound_activation_ratio, "solver.bound_activation_ratio", 1, kRatio),
      CBMPC_DOUBLE_FIELD(braking_deceleration, "braking.deceleration", 3, kPositive),
      CBMPC_DOUBLE_FIELD(braking_jerk, "braking.jerk", 3, kPositive),
  };
  return table;
}

std::size_t elementSize(const Field& f) { return f.is_int ? sizeof(int) : sizeof(double); }

double* doubleAt(cbmpc_settings& s, const Field& f, int i) {
  return reinterpret_cast<double*>(reinterpret_cast<unsigned char*>(&s) + f.offset) + i;
}
double getDouble(const cbmpc_settings& s, const Field& f, int i) {
  double v;
  std::memcpy(&v, reinterpret_cast<const unsigned char*>(&s) + f.offset + i * sizeof v, sizeof v);
  return v;
}
// Int fields (the enums among them) through their bytes: an enum member holding an invalid
// value is never loaded as the enum type (UBSan's -fsanitize=enum would rightly object).
void setInt(cbmpc_settings& s, const Field& f, int v) {
  std::memcpy(reinterpret_cast<unsigned char*>(&s) + f.offset, &v, sizeof v);
}
int getInt(const cbmpc_settings& s, const Field& f) {
  int v;
  std::memcpy(&v, reinterpret_cast<const unsigned char*>(&s) + f.offset, sizeof v);
  return v;
}

// The core's row of a C field, or nullptr (CapiSettingsFields fails then).
const iwander_cbmpc::FieldSpec* coreSpec(const Field& f) {
  const auto* row = iwander_cbmpc::findCbmpcSettingsField(f.core_key);
  return row ? &row->spec : nullptr;
}

std::vector<double> invalidDoubles(const Field& f) {
  switch (f.kind) {
    case Kind::kPositive: return {kNaN, kInf, -kInf, 0.0, -0.0, -1.0};
    case Kind::kNonNegative: return {kNaN, kInf, -kInf, -1e-12, -1.0};
    case Kind::kRatio: return {kNaN, kInf, -kInf, 0.0, -0.5, 1.0 + 1e-12, 2.0};
    case Kind::kBounded: return {kNaN, kInf, -kInf, -1e-12, -1.0, f.upper * (1 + 1e-12),
                                 2.0 * f.upper};
    case Kind::kFinite: return {kNaN, kInf, -kInf};
    case Kind::kInt: break;
  }
  return {};
}

std::vector<double> validBoundaryDoubles(const Field& f) {
  switch (f.kind) {
    case Kind::kPositive: return {1e-3};
    case Kind::kNonNegative: return {0.0};
    case Kind::kRatio: return {1.0, 1e-3};
    case Kind::kBounded: return {0.0, f.upper};
    case Kind::kFinite: return {-1e300, -1.0, 0.0, 1e300};
    case Kind::kInt: break;
  }
  return {};
}

std::vector<int> invalidInts(const Field& f) {
  std::vector<int> v = {f.lo - 1, std::numeric_limits<int>::min()};
  if (f.hi > f.lo) {
    v.push_back(f.hi + 1);
    v.push_back(std::numeric_limits<int>::max());
  }
  return v;
}

std::vector<int> validBoundaryInts(const Field& f) {
  std::vector<int> v = {f.lo};
  if (f.hi > f.lo) v.push_back(f.hi);
  return v;
}

// From the core's range: every value just outside it (and an open bound itself), and the
// closest values inside it (a closed bound itself, the largest finite one for an infinite one).
std::vector<double> coreInvalidDoubles(const iwander_cbmpc::FieldSpec& spec) {
  std::vector<double> v = {kNaN, kInf, -kInf};
  if (std::isfinite(spec.lower)) {
    if (spec.lower_open) v.push_back(spec.lower);
    v.push_back(std::nextafter(spec.lower, -kInf));
  }
  if (std::isfinite(spec.upper)) {
    if (spec.upper_open) v.push_back(spec.upper);
    v.push_back(std::nextafter(spec.upper, kInf));
  }
  return v;
}

std::vector<double> coreValidDoubles(const iwander_cbmpc::FieldSpec& spec) {
  constexpr double kMax = std::numeric_limits<double>::max();
  return {std::isfinite(spec.lower)
              ? (spec.lower_open ? std::nextafter(spec.lower, kInf) : spec.lower)
              : -kMax,
          std::isfinite(spec.upper)
              ? (spec.upper_open ? std::nextafter(spec.upper, -kInf) : spec.upper)
              : kMax};
}

std::vector<int> coreInvalidInts(const iwander_cbmpc::FieldSpec& spec) {
  std::vector<int> v;
  const double int_min = std::numeric_limits<int>::min(), int_max = std::numeric_limits<int>::max();
  if (spec.lower > int_min) {
    v.push_back(static_cast<int>(spec.lower) - 1);
    v.push_back(std::numeric_limits<int>::min());
  }
  if (spec.upper < int_max) {
    v.push_back(static_cast<int>(spec.upper) + 1);
    v.push_back(std::numeric_limits<int>::max());
  }
  return v;
}

// "step_time (ocp.step_s)", "weight_jerk[2] (ocp.weight_jerk[2])": how the message names
// component i of a field (cbmpc.h: "<c_field>[i] (<core.key>[i]): is <v>, must be ...").
std::string messageName(const Field& f, int i) {
  const std::string index = f.count > 1 ? "[" + std::to_string(i) + "]" : "";
  return std::string(f.name) + index + " (" + f.core_key + index + "): is ";
}

// One invalid settings struct and what it must be reported as.
struct Case {
  std::string what;
  cbmpc_settings settings;
  const Field* field;
  int component;
};

std::string valueText(double v) {
  std::ostringstream text;
  text << std::setprecision(17) << v;
  return text.str();
}

std::vector<Case> invalidCases() {
  std::vector<Case> cases;
  for (const Field& f : fields()) {
    const iwander_cbmpc::FieldSpec* spec = coreSpec(f);
    if (f.is_int) {
      std::vector<int> values = invalidInts(f);
      if (spec) {
        const std::vector<int> more = coreInvalidInts(*spec);
        values.insert(values.end(), more.begin(), more.end());
      }
      for (int v : values) {
        Case c{std::string(f.name) + " = " + std::to_string(v), defaults(), &f, 0};
        setInt(c.settings, f, v);
        cases.push_back(c);
      }
      continue;
    }
    std::vector<double> values = invalidDoubles(f);
    if (spec) {
      const std::vector<double> more = coreInvalidDoubles(*spec);
      values.insert(values.end(), more.begin(), more.end());
    }
    for (int i = 0; i < f.count; ++i) {
      for (double v : values) {
        Case c{std::string(f.name) + "[" + std::to_string(i) + "] = " + valueText(v), defaults(),
               &f, i};
        *doubleAt(c.settings, f, i) = v;
        cases.push_back(c);
      }
    }
  }
  return cases;
}

// ---- (a) defaults ----------------------------------------------------------------------------

TEST(CapiSettingsLayout, FieldTableCoversTheWholeStruct) {
  // struct_size comes first; each field starts where the previous one ends, plus only the
  // padding its alignment needs, and the struct ends after the last: a field added to the
  // header must be added here too.
  EXPECT_EQ(offsetof(cbmpc_settings, struct_size), 0u);
  EXPECT_EQ(sizeof(cbmpc_settings::struct_size), sizeof(std::size_t));
  std::size_t end = sizeof(std::size_t);
  for (const Field& f : fields()) {
    const std::size_t align = f.is_int ? alignof(int) : alignof(double);
    const std::size_t expected = (end + align - 1) / align * align;
    EXPECT_EQ(f.offset, expected) << f.name << ": a field before it is missing from the table";
    EXPECT_EQ(f.bytes, f.count * elementSize(f))
        << f.name << ": " << f.bytes << " bytes, the table says " << f.count << " x "
        << elementSize(f);
    end = f.offset + f.count * elementSize(f);
  }
  EXPECT_EQ(sizeof(cbmpc_settings), (end + alignof(double) - 1) / alignof(double) * alignof(double))
      << "fields after the last one in the table";
  EXPECT_EQ(fields().size(), 32u);
  // The C enums are stored as int (cbmpc.h), whatever the compiler picks for an enum.
  EXPECT_EQ(sizeof(cbmpc_row_face), sizeof(int));
  EXPECT_EQ(sizeof(cbmpc_input_penalty), sizeof(int));
}

TEST(CapiSettingsFields, CoreKeysAreExactlyTheCoreFieldTable) {
  // Every core setting is reachable from C, each by one field, and no C field names a setting
  // the core does not have.
  std::set<std::string> ours, core;
  for (const Field& f : fields()) {
    EXPECT_TRUE(ours.insert(f.core_key).second) << f.core_key << " twice in the C table";
  }
  for (const auto& row : iwander_cbmpc::cbmpcSettingsFields()) {
    EXPECT_TRUE(core.insert(row.spec.key).second) << row.spec.key << " twice in the core table";
  }
  EXPECT_EQ(ours, core);
  for (const std::string& key : core) {
    EXPECT_EQ(ours.count(key), 1u) << "core setting " << key << " has no C field";
  }
  for (const std::string& key : ours) {
    EXPECT_EQ(core.count(key), 1u) << "C field of " << key << ", which the core does not have";
  }
}

TEST(CapiSettingsFields, EachFieldHasItsCoreRowsTypeCountAndRange) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.name);
    const iwander_cbmpc::FieldSpec* spec = coreSpec(f);
    ASSERT_NE(spec, nullptr) << "no core setting " << f.core_key;
    // kReal -> double x size; kInteger and kChoice -> one int.
    EXPECT_EQ(f.is_int, spec->type != iwander_cbmpc::FieldType::kReal);
    EXPECT_EQ(f.count, f.is_int ? 1 : spec->size);
    if (f.is_int) {
      EXPECT_EQ(spec->size, 1);
    }
    // The range written here by hand is the core's.
    double lower = 0.0, upper = kInf;
    bool lower_open = false, upper_open = true;
    switch (f.kind) {
      case Kind::kPositive: lower_open = true; break;
      case Kind::kNonNegative: break;
      case Kind::kRatio: lower_open = true; upper = 1.0; upper_open = false; break;
      case Kind::kBounded: upper = f.upper; upper_open = false; break;
      case Kind::kFinite: lower = -kInf; lower_open = true; break;
      case Kind::kInt:
        lower = f.lo;
        upper = f.hi;
        upper_open = false;
        break;
    }
    EXPECT_EQ(spec->lower, lower);
    EXPECT_EQ(spec->lower_open, lower_open);
    EXPECT_EQ(spec->upper, upper);
    EXPECT_EQ(spec->upper_open, upper_open);
    if (spec->type == iwander_cbmpc::FieldType::kChoice) {
      EXPECT_EQ(spec->choices.size(), static_cast<std::size_t>(f.hi - f.lo + 1));
    }
  }
  // The C enums' values are the core choices' indices.
  const auto* row_face = iwander_cbmpc::findCbmpcSettingsField("ocp.row_face");
  const auto* effort = iwander_cbmpc::findCbmpcSettingsField("ocp.effort_term");
  ASSERT_NE(row_face, nullptr);
  ASSERT_NE(effort, nullptr);
  EXPECT_EQ(iwander_cbmpc::choiceIndex(row_face->spec, "largest_value"),
            CBMPC_ROW_FACE_LARGEST_VALUE);
  EXPECT_EQ(iwander_cbmpc::choiceIndex(row_face->spec, "largest_row"), CBMPC_ROW_FACE_LARGEST_ROW);
  EXPECT_EQ(iwander_cbmpc::choiceIndex(effort->spec, "absolute"), CBMPC_PENALTY_ABSOLUTE);
  EXPECT_EQ(iwander_cbmpc::choiceIndex(effort->spec, "reference_deviation"),
            CBMPC_PENALTY_REFERENCE_DEVIATION);
}

TEST(CapiSettingsFields, DefaultsAreTheCoresDefaults) {
  // cbmpc_default_settings() writes the core's in-class defaults into the field of each key.
  const cbmpc_settings s = defaults();
  const iwander_cbmpc::CbmpcSettings core;
  for (const Field& f : fields()) {
    const auto* row = iwander_cbmpc::findCbmpcSettingsField(f.core_key);
    ASSERT_NE(row, nullptr) << f.core_key;
    for (int i = 0; i < f.count; ++i) {
      const double ours = f.is_int ? getInt(s, f) : getDouble(s, f, i);
      EXPECT_EQ(ours, row->get(core, i)) << f.name << "[" << i << "] (" << f.core_key << ")";
    }
  }
}

TEST(CapiDefaults, OverwriteEveryFieldOfASentinelFilledStruct) {
  cbmpc_settings s;
  std::memset(&s, 0xA5, sizeof s);
  unsigned char sentinel[sizeof(double)];
  std::memset(sentinel, 0xA5, sizeof sentinel);
  ASSERT_EQ(cbmpc_default_settings(&s, sizeof s), CBMPC_OK);
  EXPECT_EQ(s.struct_size, sizeof s);
  for (const Field& f : fields()) {
    for (int i = 0; i < f.count; ++i) {
      const unsigned char* bytes =
          reinterpret_cast<const unsigned char*>(&s) + f.offset + i * elementSize(f);
      EXPECT_NE(std::memcmp(bytes, sentinel, elementSize(f)), 0)
          << f.name << "[" << i << "] still holds the 0xA5 sentinel";
    }
  }
  char message[256] = "unset";
  EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_OK) << message;
  EXPECT_STREQ(message, "") << "a successful validation writes an empty message";
}

TEST(CapiDefaults, OverwriteEveryFieldOfANaNFilledStruct) {
  cbmpc_settings s;
  std::memset(&s, 0, sizeof s);
  constexpr int kIntSentinel = -123456789;
  for (const Field& f : fields()) {
    for (int i = 0; i < f.count; ++i) {
      if (f.is_int) setInt(s, f, kIntSentinel);
      else *doubleAt(s, f, i) = kNaN;
    }
  }
  ASSERT_EQ(cbmpc_default_settings(&s, sizeof s), CBMPC_OK);
  for (const Field& f : fields()) {
    for (int i = 0; i < f.count; ++i) {
      if (f.is_int) EXPECT_NE(getInt(s, f), kIntSentinel) << f.name;
      else EXPECT_TRUE(std::isfinite(*doubleAt(s, f, i))) << f.name << "[" << i << "]";
    }
  }
  EXPECT_EQ(cbmpc_validate_settings(&s, nullptr, 0), CBMPC_OK);
}

TEST(CapiDefaults, NullIsRefused) {
  EXPECT_EQ(cbmpc_default_settings(nullptr, sizeof(cbmpc_settings)), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_default_settings(nullptr, 0), CBMPC_ERROR_NULL_ARGUMENT);
}

// ---- (a') the ABI guard: struct_size -----------------------------------------------------------

// cbmpc_settings of cbmpc.h 0.2.0 (commit ac700b2, the last with CBMPC_VERSION 0.2), as a
// program built against that header lays it out: no struct_size, admittance_mass first.
typedef struct cbmpc_settings_v0_2 {
  double admittance_mass[3];
  double admittance_damping[3];
  double footprint_half_length;
  double footprint_half_width;
  int horizon_steps;
  double step_time;
  double weight_tracking[3];
  double weight_effort[3];
  double weight_jerk[3];
  double cbf_rate;
  double input_limit[3];
  double slack_weight_linear;
  double slack_weight_quadratic;
  int max_obstacles;
  double safety_margin;
  int row_face;
  double corner_face_margin;
  double inner_constraint_tolerance;
  double constraint_backoff;
  double feasibility_tolerance;
  double relative_cost_tolerance;
  int max_inner_iterations;
  int max_outer_iterations;
  double max_solve_time;
  double working_set_margin;
  double bound_activation_ratio;
  double braking_deceleration[3];
  double braking_jerk[3];
} cbmpc_settings_v0_2;
static_assert(sizeof(cbmpc_settings_v0_2) < sizeof(cbmpc_settings),
              "the 0.2 struct is the smaller one (the buffers below rely on it)");
static_assert(sizeof(void*) != 8 || sizeof(cbmpc_settings_v0_2) == 344,
              "0.2's sizeof on LP64 (fuzz/make_seeds.py's SETTINGS_V0_2_SIZE)");

// What cbmpc_default_settings() of 0.2 wrote (its header's documented defaults).
cbmpc_settings_v0_2 defaultsV02() {
  cbmpc_settings_v0_2 s;
  std::memset(&s, 0, sizeof s);
  const double mass[3] = {20.0, 20.0, 20.0}, damping[3] = {20.0, 20.0, 20.0};
  const double q[3] = {15.0, 15.0, 45.0}, r[3] = {25.0, 25.0, 50.0}, k[3] = {0.1, 0.1, 0.3};
  const double limit[3] = {1.0, 1.0, 1.5}, decel[3] = {1.0, 1.0, 2.0}, jerk[3] = {4.0, 4.0, 8.0};
  std::memcpy(s.admittance_mass, mass, sizeof mass);
  std::memcpy(s.admittance_damping, damping, sizeof damping);
  s.footprint_half_length = 0.45;
  s.footprint_half_width = 0.40;
  s.horizon_steps = 20;
  s.step_time = 0.1;
  std::memcpy(s.weight_tracking, q, sizeof q);
  std::memcpy(s.weight_effort, r, sizeof r);
  std::memcpy(s.weight_jerk, k, sizeof k);
  s.cbf_rate = 1.0;
  std::memcpy(s.input_limit, limit, sizeof limit);
  s.slack_weight_linear = 1e4;
  s.slack_weight_quadratic = 1e4;
  s.max_obstacles = 20;
  s.safety_margin = 0.01;
  s.row_face = 1;
  s.corner_face_margin = 0.02;
  s.inner_constraint_tolerance = 1e-8;
  s.constraint_backoff = 1e-7;
  s.feasibility_tolerance = 1e-6;
  s.relative_cost_tolerance = 5e-8;
  s.max_inner_iterations = 200;
  s.max_outer_iterations = 16;
  s.max_solve_time = 0.05;
  s.working_set_margin = 0.05;
  s.bound_activation_ratio = 0.95;
  std::memcpy(s.braking_deceleration, decel, sizeof decel);
  std::memcpy(s.braking_jerk, jerk, sizeof jerk);
  return s;
}

// A 0.2 struct at the start of a zeroed buffer of sizeof(cbmpc_settings): the library reads
// struct_size (the bytes of admittance_mass[0] = 20.0) and nothing else, but the buffer keeps
// even a library that read further inside memory this test owns (ASan stays quiet).
struct V02Buffer {
  alignas(cbmpc_settings) unsigned char bytes[sizeof(cbmpc_settings)];
  V02Buffer() {
    std::memset(bytes, 0, sizeof bytes);
    const cbmpc_settings_v0_2 old = defaultsV02();
    std::memcpy(bytes, &old, sizeof old);
  }
  const cbmpc_settings* settings() const { return reinterpret_cast<const cbmpc_settings*>(bytes); }
};

// Sizes a caller of another header might pass.
std::vector<std::size_t> foreignSizes() {
  return {sizeof(cbmpc_settings) - 8, sizeof(cbmpc_settings) + 8, 0, 1,
          sizeof(cbmpc_settings_v0_2), sizeof(cbmpc_settings) - 1,
          std::numeric_limits<std::size_t>::max()};
}

TEST(CapiAbi, DefaultSettingsRefusesAnotherStructSizeAndWritesNothing) {
  for (std::size_t size : foreignSizes()) {
    SCOPED_TRACE("struct_size " + std::to_string(size));
    // Room for the larger sizes too: a library that wrote `size` bytes would show in the tail.
    alignas(cbmpc_settings) unsigned char buffer[sizeof(cbmpc_settings) + 64];
    std::memset(buffer, 0xA5, sizeof buffer);
    unsigned char expected[sizeof buffer];
    std::memset(expected, 0xA5, sizeof expected);
    EXPECT_EQ(cbmpc_default_settings(reinterpret_cast<cbmpc_settings*>(buffer), size),
              CBMPC_ERROR_ABI_MISMATCH);
    EXPECT_EQ(std::memcmp(buffer, expected, sizeof buffer), 0) << "a refused call wrote";
  }
}

TEST(CapiAbi, AVersion02StructIsRefusedByValidateAndCreate) {
  const V02Buffer old;
  const V02Buffer untouched;
  char message[512] = "";
  EXPECT_EQ(cbmpc_validate_settings(old.settings(), nullptr, 0), CBMPC_ERROR_ABI_MISMATCH);
  EXPECT_EQ(cbmpc_validate_settings(old.settings(), message, sizeof message),
            CBMPC_ERROR_ABI_MISMATCH);
  EXPECT_NE(std::string(message).find("struct_size"), std::string::npos) << message;

  cbmpc_controller* dummy = reinterpret_cast<cbmpc_controller*>(&message);
  cbmpc_controller* out = dummy;
  char create_message[512] = "";
  EXPECT_EQ(cbmpc_create(old.settings(), &out, create_message, sizeof create_message),
            CBMPC_ERROR_ABI_MISMATCH);
  EXPECT_EQ(out, nullptr) << "*out must be NULL after a refused create";
  if (out != nullptr && out != dummy) cbmpc_destroy(out);
  EXPECT_NE(std::string(create_message).find("struct_size"), std::string::npos)
      << create_message;
  EXPECT_STREQ(create_message, message) << "create and validate describe the same problem";
  EXPECT_EQ(std::memcmp(old.bytes, untouched.bytes, sizeof old.bytes), 0)
      << "the settings are const";
}

TEST(CapiAbi, NothingPastAVersion02StructIsRead) {
  // The 0.2 struct ends at an inaccessible page: reading one byte past its own size (any field
  // of the new layout) faults. Only struct_size, its first 8 bytes, may be read.
  const long page_size = sysconf(_SC_PAGESIZE);
  ASSERT_GT(page_size, 0);
  const std::size_t page = static_cast<std::size_t>(page_size);
  ASSERT_GE(page, sizeof(cbmpc_settings_v0_2));
  void* map = mmap(nullptr, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(map, MAP_FAILED);
  auto* base = static_cast<unsigned char*>(map);
  ASSERT_EQ(mprotect(base + page, page, PROT_NONE), 0);
  unsigned char* at = base + page - sizeof(cbmpc_settings_v0_2);  // 8-aligned: the size is
  const cbmpc_settings_v0_2 old = defaultsV02();
  std::memcpy(at, &old, sizeof old);
  const auto* settings = reinterpret_cast<const cbmpc_settings*>(at);
  char message[512] = "";
  EXPECT_EQ(cbmpc_validate_settings(settings, message, sizeof message), CBMPC_ERROR_ABI_MISMATCH);
  cbmpc_controller* out = nullptr;
  EXPECT_EQ(cbmpc_create(settings, &out, message, sizeof message), CBMPC_ERROR_ABI_MISMATCH);
  EXPECT_EQ(out, nullptr);
  // A 0.2 program's cbmpc_default_settings(&s) passed its own size: refused, nothing written.
  EXPECT_EQ(cbmpc_default_settings(reinterpret_cast<cbmpc_settings*>(at), sizeof old),
            CBMPC_ERROR_ABI_MISMATCH);
  EXPECT_EQ(std::memcmp(at, &old, sizeof old), 0);
  munmap(map, 2 * page);
}

TEST(CapiAbi, AWrongStructSizeOnDefaultSettingsIsRefusedByValidateAndCreate) {
  for (std::size_t size : foreignSizes()) {
    SCOPED_TRACE("struct_size " + std::to_string(size));
    cbmpc_settings s = defaults();
    s.struct_size = size;
    char message[512] = "";
    EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_ERROR_ABI_MISMATCH);
    EXPECT_NE(std::string(message).find("struct_size"), std::string::npos) << message;
    cbmpc_controller* out = reinterpret_cast<cbmpc_controller*>(&s);
    char create_message[512] = "";
    EXPECT_EQ(cbmpc_create(&s, &out, create_message, sizeof create_message),
              CBMPC_ERROR_ABI_MISMATCH);
    EXPECT_EQ(out, nullptr);
    EXPECT_STREQ(create_message, message);
    // The size is checked first: the fields of a struct of unknown layout are not looked at.
    s.cbf_rate = kNaN;
    EXPECT_EQ(cbmpc_validate_settings(&s, nullptr, 0), CBMPC_ERROR_ABI_MISMATCH);
    s.struct_size = sizeof s;
    EXPECT_EQ(cbmpc_validate_settings(&s, nullptr, 0), CBMPC_ERROR_INVALID_SETTING);
  }
}

// ---- (b) an invalid setting is CBMPC_ERROR_INVALID_SETTING, named in the message ---------------

TEST(CapiStatus, CodesKeepTheirValuesAndNames) {
  // The values are ABI; each has its own text.
  const std::pair<cbmpc_status, int> codes[] = {
      {CBMPC_OK, 0},
      {CBMPC_ERROR_NULL_ARGUMENT, 1},
      {CBMPC_ERROR_INVALID_INPUT, 2},
      {CBMPC_ERROR_TOO_MANY_POINTS, 3},
      {CBMPC_ERROR_BUFFER_TOO_SMALL, 4},
      {CBMPC_ERROR_OUT_OF_MEMORY, 5},
      {CBMPC_ERROR_INTERNAL, 6},
      {CBMPC_ERROR_NO_RESULT, 7},
      {CBMPC_ERROR_ABI_MISMATCH, 8},
      {CBMPC_ERROR_INVALID_SETTING, 9}};
  // 15: a value of the enum type (0 .. 15 for 0 .. 9) that names no code. A C caller may pass
  // any int; this C++ test stays within the type's values.
  const std::string unknown = cbmpc_status_string(static_cast<cbmpc_status>(15));
  std::set<std::string> texts;
  for (const auto& [code, value] : codes) {
    EXPECT_EQ(static_cast<int>(code), value);
    const std::string text = cbmpc_status_string(code);
    EXPECT_NE(text, unknown) << value;
    EXPECT_FALSE(text.empty()) << value;
    EXPECT_TRUE(texts.insert(text).second) << value << " shares its text: " << text;
  }
  EXPECT_EQ(cbmpc_status_string(static_cast<cbmpc_status>(10)), unknown)
      << "no code after CBMPC_ERROR_INVALID_SETTING";
}

TEST(CapiInvalidSettings, ValidateAndCreateReturnInvalidSetting) {
  for (const Case& c : invalidCases()) {
    SCOPED_TRACE(c.what);
    EXPECT_EQ(cbmpc_validate_settings(&c.settings, nullptr, 0), CBMPC_ERROR_INVALID_SETTING);
    char message[512] = "";
    EXPECT_EQ(cbmpc_validate_settings(&c.settings, message, sizeof message),
              CBMPC_ERROR_INVALID_SETTING);
    EXPECT_STRNE(message, "");
    // *out is cleared even when it held a pointer: a caller never sees a stale handle.
    cbmpc_controller* dummy = reinterpret_cast<cbmpc_controller*>(&message);
    cbmpc_controller* out = dummy;
    char create_message[512] = "";
    EXPECT_EQ(cbmpc_create(&c.settings, &out, create_message, sizeof create_message),
              CBMPC_ERROR_INVALID_SETTING);
    EXPECT_EQ(out, nullptr);
    if (out != nullptr && out != dummy) cbmpc_destroy(out);
    EXPECT_STREQ(create_message, message) << "create and validate describe the same problem";
  }
}

TEST(CapiInvalidSettings, MessageNamesTheCFieldAndItsCoreKey) {
  // The caller wrote a C field name; the message leads back to it, and to the core key the
  // parameter files and the README use: "weight_jerk[2] (ocp.weight_jerk[2]): is -1, ...".
  for (const Case& c : invalidCases()) {
    SCOPED_TRACE(c.what);
    char message[512] = "";
    cbmpc_validate_settings(&c.settings, message, sizeof message);
    const std::string text(message);
    EXPECT_NE(text.find(c.field->name), std::string::npos)
        << "message \"" << message << "\" does not mention " << c.field->name;
    const std::string name = messageName(*c.field, c.component);
    EXPECT_EQ(text.find(name), 0u) << "message \"" << message << "\" does not start with \""
                                   << name << "\"";
    EXPECT_NE(text.find("must be"), std::string::npos) << message;
  }
}

TEST(CapiInvalidSettings, DocumentedBoundaryValuesAreValid) {
  for (const Field& f : fields()) {
    if (f.is_int) {
      for (int v : validBoundaryInts(f)) {
        cbmpc_settings s = defaults();
        setInt(s, f, v);
        char message[512] = "";
        EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_OK)
            << f.name << " = " << v << ": " << message;
      }
      continue;
    }
    for (double v : validBoundaryDoubles(f)) {
      cbmpc_settings s = defaults();
      for (int i = 0; i < f.count; ++i) *doubleAt(s, f, i) = v;
      char message[512] = "";
      EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_OK)
          << f.name << " = " << v << ": " << message;
    }
  }
}

TEST(CapiInvalidSettings, ValuesAtTheCoreRangesEdgesAreValid) {
  for (const Field& f : fields()) {
    const iwander_cbmpc::FieldSpec* spec = coreSpec(f);
    ASSERT_NE(spec, nullptr) << f.core_key;
    if (f.is_int) {
      for (double v : {spec->lower, spec->upper}) {
        cbmpc_settings s = defaults();
        setInt(s, f, static_cast<int>(v));
        char message[512] = "";
        EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_OK)
            << f.name << " = " << v << ": " << message;
      }
      continue;
    }
    for (double v : coreValidDoubles(*spec)) {
      for (int i = 0; i < f.count; ++i) {
        cbmpc_settings s = defaults();
        *doubleAt(s, f, i) = v;
        char message[512] = "";
        EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_OK)
            << f.name << "[" << i << "] = " << valueText(v) << ": " << message;
      }
    }
  }
}

TEST(CapiInvalidSettings, MessageIsTruncatedAndTerminatedWithinTheBuffer) {
  cbmpc_settings s = defaults();
  s.cbf_rate = -1.0;
  char message[16];
  std::memset(message, 'x', sizeof message);
  EXPECT_EQ(cbmpc_validate_settings(&s, message, 8), CBMPC_ERROR_INVALID_SETTING);
  EXPECT_EQ(std::strlen(message), 7u);
  EXPECT_EQ(message[8], 'x') << "wrote past message_size";
  std::memset(message, 'x', sizeof message);
  EXPECT_EQ(cbmpc_validate_settings(&s, message, 0), CBMPC_ERROR_INVALID_SETTING);
  EXPECT_EQ(message[0], 'x') << "message_size 0 must leave the buffer alone";
}

TEST(CapiInvalidSettings, EveryInvalidFieldIsNamed) {
  // Two bad fields and all three components of a third: one status, every one named.
  cbmpc_settings s = defaults();
  s.braking_jerk[2] = 0.0;
  s.step_time = kNaN;
  for (double& k : s.weight_jerk) k = -1.0;
  int effort = 7;
  std::memcpy(&s.effort_term, &effort, sizeof effort);
  char message[2048] = "";
  EXPECT_EQ(cbmpc_validate_settings(&s, message, sizeof message), CBMPC_ERROR_INVALID_SETTING);
  const std::string text(message);
  for (const char* name :
       {"step_time (ocp.step_s): is nan", "braking_jerk[2] (braking.jerk[2]): is 0",
        "weight_jerk[0] (ocp.weight_jerk[0]): is -1", "weight_jerk[1] (ocp.weight_jerk[1]): is -1",
        "weight_jerk[2] (ocp.weight_jerk[2]): is -1", "effort_term (ocp.effort_term): is 7"}) {
    EXPECT_NE(text.find(name), std::string::npos) << "\"" << text << "\" lacks \"" << name << "\"";
  }
  for (const char* valid : {"braking_jerk[0]", "braking_jerk[1]", "jerk_term", "cbf_rate"}) {
    EXPECT_EQ(text.find(valid), std::string::npos) << "names the valid " << valid << ": " << text;
  }
}

// ---- (c) NULL arguments ----------------------------------------------------------------------

TEST(CapiNull, CreateRefusesNullSettingsAndNullOut) {
  const cbmpc_settings s = defaults();
  cbmpc_controller* out = reinterpret_cast<cbmpc_controller*>(&out);
  EXPECT_EQ(cbmpc_create(nullptr, &out, nullptr, 0), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(out, nullptr);
  EXPECT_EQ(cbmpc_create(&s, nullptr, nullptr, 0), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_validate_settings(nullptr, nullptr, 0), CBMPC_ERROR_NULL_ARGUMENT);
}

TEST(CapiNull, EveryCallWithANullControllerIsRefused) {
  const cbmpc_step_input in = stepInput(kPush);
  std::vector<double> reference(3 * 21, 0.0);
  cbmpc_problem problem{};
  problem.reference = reference.data();
  cbmpc_step_info i;
  double buffer[3 * 201];
  int faces[16];
  EXPECT_EQ(cbmpc_step(nullptr, &in), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_solve_problem(nullptr, &problem), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_reset(nullptr), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_step_info(nullptr, &i), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_command(nullptr, buffer), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_plan(nullptr, buffer, 3 * 201), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_predicted_states(nullptr, buffer, 3 * 201), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_reference(nullptr, buffer, 3 * 201), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_slack(nullptr, buffer, 3 * 201), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_active_faces(nullptr, faces, 16), CBMPC_ERROR_NULL_ARGUMENT);
  ASSERT_NE(cbmpc_last_error(nullptr), nullptr);
  cbmpc_destroy(nullptr);  // documented no-op: reaching the next line is the check
  SUCCEED();
}

TEST(CapiNull, NullOutputBuffersAreRefused) {
  Handle c = create();
  const cbmpc_step_input in = stepInput(kPush);
  ASSERT_EQ(cbmpc_step(c.get(), &in), CBMPC_OK);
  EXPECT_EQ(cbmpc_get_step_info(c.get(), nullptr), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_command(c.get(), nullptr), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_plan(c.get(), nullptr, 60), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_predicted_states(c.get(), nullptr, 63), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_reference(c.get(), nullptr, 63), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_get_slack(c.get(), nullptr, 20), CBMPC_ERROR_NULL_ARGUMENT);
}

TEST(CapiNull, NullStepInputOrPointsIsRefusedAndBrakes) {
  Handle c = create();
  const std::vector<double> before = driveForward(c.get(), 5);
  ASSERT_GT(before[0], 0.05);
  EXPECT_EQ(cbmpc_step(c.get(), nullptr), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_STRNE(cbmpc_last_error(c.get()), "");
  cbmpc_step_info i = info(c.get());
  EXPECT_EQ(i.outcome, CBMPC_OUTCOME_FALLBACK);
  EXPECT_LE(std::abs(i.command[0]), std::abs(before[0]));

  cbmpc_step_input in = stepInput(kPush, i.command);
  in.n_points = 3;  // points stays NULL
  EXPECT_EQ(cbmpc_step(c.get(), &in), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(info(c.get()).outcome, CBMPC_OUTCOME_FALLBACK);

  cbmpc_problem problem{};  // reference NULL
  EXPECT_EQ(cbmpc_solve_problem(c.get(), nullptr), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(cbmpc_solve_problem(c.get(), &problem), CBMPC_ERROR_NULL_ARGUMENT);
  EXPECT_STRNE(cbmpc_last_error(c.get()), "");
}

// ---- (d) getters before a result, short buffers ---------------------------------------------

void expectNoResult(const cbmpc_controller* c) {
  cbmpc_step_info i;
  double buffer[3 * 21];
  int faces[20 * 20];
  EXPECT_EQ(cbmpc_get_step_info(c, &i), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_command(c, buffer), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_plan(c, buffer, 60), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_predicted_states(c, buffer, 63), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_reference(c, buffer, 63), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_slack(c, buffer, 20), CBMPC_ERROR_NO_RESULT);
  EXPECT_EQ(cbmpc_get_active_faces(c, faces, 400), CBMPC_ERROR_NO_RESULT);
}

TEST(CapiGetters, BeforeAnyStepReturnNoResult) {
  Handle c = create();
  expectNoResult(c.get());
}

TEST(CapiGetters, ExactLengthsWorkAndOneShortIsRefusedUntouched) {
  cbmpc_settings s = testSettings();
  s.horizon_steps = 7;  // not the default, so a hard-coded 20 inside would show
  Handle c = create(s);
  const std::size_t n = 7;
  // Two points well clear of the footprint: the face array is N x 2.
  const std::vector<double> points = {2.0, 0.0, 0.0, -2.0};
  const cbmpc_step_input in = stepInput(kPush, nullptr, points);
  ASSERT_EQ(cbmpc_step(c.get(), &in), CBMPC_OK) << cbmpc_last_error(c.get());
  const cbmpc_step_info i = info(c.get());
  EXPECT_EQ(i.horizon_steps, 7);
  EXPECT_EQ(i.n_points, 2u);

  struct Getter {
    const char* name;
    std::size_t length;
    cbmpc_status (*call)(const cbmpc_controller*, double*, std::size_t);
  };
  const Getter getters[] = {
      {"plan", 3 * n, &cbmpc_get_plan},
      {"predicted_states", 3 * (n + 1), &cbmpc_get_predicted_states},
      {"reference", 3 * (n + 1), &cbmpc_get_reference},
      {"slack", n, &cbmpc_get_slack},
  };
  for (const Getter& g : getters) {
    SCOPED_TRACE(g.name);
    std::vector<double> out(g.length + 1, -7.0);
    EXPECT_EQ(g.call(c.get(), out.data(), g.length - 1), CBMPC_ERROR_BUFFER_TOO_SMALL);
    for (double v : out) EXPECT_EQ(v, -7.0) << "a refused call wrote into the buffer";
    EXPECT_EQ(g.call(c.get(), out.data(), g.length), CBMPC_OK);
    for (std::size_t k = 0; k < g.length; ++k) EXPECT_TRUE(std::isfinite(out[k])) << k;
    EXPECT_EQ(out[g.length], -7.0) << "wrote past the documented length";
    EXPECT_EQ(g.call(c.get(), out.data(), g.length + 1), CBMPC_OK) << "longer is fine";
  }
  std::vector<int> faces(2 * n + 1, -7);
  EXPECT_EQ(cbmpc_get_active_faces(c.get(), faces.data(), 2 * n - 1),
            CBMPC_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(faces[0], -7);
  EXPECT_EQ(cbmpc_get_active_faces(c.get(), faces.data(), 2 * n), CBMPC_OK);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(faces[2 * k], 0) << "point (2, 0) is beyond the front face at step " << k;
    EXPECT_EQ(faces[2 * k + 1], 3) << "point (0, -2) is beyond the right face at step " << k;
  }
  EXPECT_EQ(faces[2 * n], -7);
}

// ---- (e) invalid step input brakes ------------------------------------------------------------

struct BadInput {
  const char* what;
  void (*spoil)(double wrench[3], double velocity[3], std::vector<double>& points);
};

void expectBraking(const cbmpc_controller* c, const std::vector<double>& before) {
  const cbmpc_step_info i = info(c);
  EXPECT_EQ(i.outcome, CBMPC_OUTCOME_FALLBACK);
  EXPECT_EQ(i.fallback_reason, CBMPC_FALLBACK_INVALID_INPUT);
  double command[3];
  ASSERT_EQ(cbmpc_get_command(c, command), CBMPC_OK);
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(std::isfinite(command[d])) << d;
    EXPECT_EQ(command[d], i.command[d]) << d;
    // Slowing down: never faster than the last command, never reversed.
    EXPECT_LE(std::abs(command[d]), std::abs(before[d])) << "channel " << d;
    EXPECT_GE(command[d] * before[d], 0.0) << "channel " << d << " reversed";
  }
  EXPECT_LT(command[0], before[0]) << "forward speed must visibly drop";
  // The plan getter returns the braking profile over the horizon, starting at the command.
  const std::vector<double> u = plan(c, i.horizon_steps);
  EXPECT_EQ(u[0], command[0]);
  for (int k = 0; k < i.horizon_steps; ++k) {
    EXPECT_TRUE(std::isfinite(u[3 * k])) << k;
    EXPECT_LE(std::abs(u[3 * k]), std::abs(before[0])) << "braking plan speeds up at step " << k;
  }
}

TEST(CapiInvalidInput, NonFiniteNumbersReturnInvalidInputAndBrake) {
  const BadInput cases[] = {
      {"NaN wrench", [](double w[3], double*, std::vector<double>&) { w[0] = kNaN; }},
      {"-Inf torque", [](double w[3], double*, std::vector<double>&) { w[2] = -kInf; }},
      {"NaN velocity", [](double*, double v[3], std::vector<double>&) { v[1] = kNaN; }},
      {"Inf point", [](double*, double*, std::vector<double>& p) { p[2] = kInf; }},
      {"NaN point y", [](double*, double*, std::vector<double>& p) { p[5] = kNaN; }},
  };
  for (const BadInput& bad : cases) {
    SCOPED_TRACE(bad.what);
    Handle c = create();
    const std::vector<double> before = driveForward(c.get(), 5);
    ASSERT_GT(before[0], 0.05) << "drive forward first, so that braking is visible";
    double wrench[3] = {kPush, 0.0, 0.0};
    double velocity[3] = {before[0], before[1], before[2]};
    std::vector<double> points = {3.0, 0.0, 3.0, 1.0, 3.0, -1.0};
    bad.spoil(wrench, velocity, points);
    cbmpc_step_input in = stepInput(kPush, velocity, points);
    std::memcpy(in.wrench, wrench, sizeof in.wrench);
    EXPECT_EQ(cbmpc_step(c.get(), &in), CBMPC_ERROR_INVALID_INPUT);
    EXPECT_STRNE(cbmpc_last_error(c.get()), "");
    expectBraking(c.get(), before);
  }
}

TEST(CapiInvalidInput, TooManyPointsReturnsItsCodeAndBrakes) {
  Handle c = create();
  const std::vector<double> before = driveForward(c.get(), 5);
  ASSERT_GT(before[0], 0.05);
  std::vector<double> points;
  for (int i = 0; i < 21; ++i) {  // max_obstacles + 1, all far away and finite
    points.push_back(5.0);
    points.push_back(0.1 * i);
  }
  const cbmpc_step_input in = stepInput(kPush, before.data(), points);
  EXPECT_EQ(cbmpc_step(c.get(), &in), CBMPC_ERROR_TOO_MANY_POINTS);
  EXPECT_STRNE(cbmpc_last_error(c.get()), "");
  expectBraking(c.get(), before);
}

TEST(CapiInvalidInput, BrakingNeverAddsSpeedEvenRightAfterAHardPush) {
  // A hard push makes the plan accelerate fast; a sensor dropout right then must still not
  // command more speed than the last command (cbmpc.h: "slow down and stop").
  Handle c = create();
  double velocity[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    const cbmpc_step_input in = stepInput(4.0 * kPush, velocity);
    ASSERT_EQ(cbmpc_step(c.get(), &in), CBMPC_OK) << cbmpc_last_error(c.get());
    ASSERT_EQ(cbmpc_get_command(c.get(), velocity), CBMPC_OK);
  }
  const std::vector<double> before(velocity, velocity + 3);
  ASSERT_GT(before[0], 0.05);
  double nan_wrench_velocity[3] = {before[0], before[1], before[2]};
  cbmpc_step_input in = stepInput(kNaN, nan_wrench_velocity);
  EXPECT_EQ(cbmpc_step(c.get(), &in), CBMPC_ERROR_INVALID_INPUT);
  expectBraking(c.get(), before);
}

TEST(CapiInvalidInput, RepeatedInvalidStepsComeToAStop) {
  Handle c = create();
  std::vector<double> previous = driveForward(c.get(), 8);
  ASSERT_GT(previous[0], 0.1);
  for (int k = 0; k < 30; ++k) {
    const cbmpc_step_input in = stepInput(kNaN, previous.data());
    ASSERT_EQ(cbmpc_step(c.get(), &in), CBMPC_ERROR_INVALID_INPUT);
    double command[3];
    ASSERT_EQ(cbmpc_get_command(c.get(), command), CBMPC_OK);
    EXPECT_LE(std::abs(command[0]), std::abs(previous[0]) + 1e-15) << "step " << k;
    previous.assign(command, command + 3);
  }
  EXPECT_EQ(previous[0], 0.0) << "3 s of braking at 1 m/s^2 stop the walker";
}

// ---- (f) last_error ---------------------------------------------------------------------------

TEST(CapiLastError, EmptyAfterASuccessfulCall) {
  Handle c = create();
  EXPECT_STREQ(cbmpc_last_error(c.get()), "") << "a fresh handle has no error";
  const cbmpc_step_input bad = stepInput(kNaN);
  const cbmpc_step_input good = stepInput(kPush);
  ASSERT_EQ(cbmpc_step(c.get(), &bad), CBMPC_ERROR_INVALID_INPUT);
  ASSERT_STRNE(cbmpc_last_error(c.get()), "");
  ASSERT_EQ(cbmpc_step(c.get(), &good), CBMPC_OK);
  EXPECT_STREQ(cbmpc_last_error(c.get()), "") << "after a successful step";

  ASSERT_EQ(cbmpc_step(c.get(), &bad), CBMPC_ERROR_INVALID_INPUT);
  ASSERT_EQ(cbmpc_reset(c.get()), CBMPC_OK);
  EXPECT_STREQ(cbmpc_last_error(c.get()), "") << "after a successful reset";

  std::vector<double> reference(3 * 21, 0.0);
  cbmpc_problem problem{};
  ASSERT_EQ(cbmpc_solve_problem(c.get(), &problem), CBMPC_ERROR_NULL_ARGUMENT);
  ASSERT_STRNE(cbmpc_last_error(c.get()), "");
  problem.reference = reference.data();
  ASSERT_EQ(cbmpc_solve_problem(c.get(), &problem), CBMPC_OK) << cbmpc_last_error(c.get());
  EXPECT_STREQ(cbmpc_last_error(c.get()), "") << "after a successful solve";
}

// ---- (g) solve_problem leaves the history alone -----------------------------------------------

// x_ref_k = (0.05 k, 0.01 k, 0.02 k): a gentle forward-left arc, row 0 = 0.
std::vector<double> arcReference(int n) {
  std::vector<double> r(3 * static_cast<std::size_t>(n + 1));
  for (int k = 0; k <= n; ++k) {
    r[3 * k] = 0.05 * k;
    r[3 * k + 1] = 0.01 * k;
    r[3 * k + 2] = 0.02 * k;
  }
  return r;
}

cbmpc_problem arcProblem(const std::vector<double>& reference,
                         const std::vector<double>& points) {
  cbmpc_problem p{};
  p.reference = reference.data();
  // A history unlike "at rest", so that leaking it into the handle would show.
  p.previous_input[0] = 0.4;
  p.previous_input[2] = 0.1;
  p.previous_input2[0] = 0.35;
  p.previous_input2[2] = 0.05;
  p.warm_start = nullptr;
  p.points = points.data();
  p.n_points = points.size() / 2;
  return p;
}

TEST(CapiSolveProblem, ReturnsAFullPlanForTheGivenReference) {
  Handle c = create();
  const int n = 20;
  const std::vector<double> reference = arcReference(n);
  const std::vector<double> points = {1.5, 0.0};
  const cbmpc_problem p = arcProblem(reference, points);
  ASSERT_EQ(cbmpc_solve_problem(c.get(), &p), CBMPC_OK) << cbmpc_last_error(c.get());
  const cbmpc_step_info i = info(c.get());
  EXPECT_NE(i.outcome, CBMPC_OUTCOME_FALLBACK) << cbmpc_fallback_reason_string(i.fallback_reason);
  EXPECT_EQ(i.horizon_steps, n);
  EXPECT_EQ(i.n_points, 1u);
  std::vector<double> u(3 * n + 1, -7.0);
  EXPECT_EQ(cbmpc_get_plan(c.get(), u.data(), 3 * n - 1), CBMPC_ERROR_BUFFER_TOO_SMALL);
  ASSERT_EQ(cbmpc_get_plan(c.get(), u.data(), 3 * n), CBMPC_OK);
  EXPECT_EQ(u[3 * n], -7.0);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(u[d], i.command[d]);
  EXPECT_GT(u[0], 0.0) << "the reference moves forward";
  // The reference getter returns exactly the reference that was passed in.
  std::vector<double> back(reference.size(), kNaN);
  ASSERT_EQ(cbmpc_get_reference(c.get(), back.data(), back.size()), CBMPC_OK);
  for (std::size_t k = 0; k < reference.size(); ++k) EXPECT_EQ(back[k], reference[k]) << k;
}

// Values a caller may pass by mistake or malice, and ordinary ones.
double drawValue(std::mt19937& rng, double ordinary_scale) {
  static const double kExtremes[] = {0.0, 1e10, -1e10, std::numeric_limits<double>::max(),
                                     -std::numeric_limits<double>::max(), 1e300, -1e300, kNaN,
                                     kInf, -kInf, std::numeric_limits<double>::denorm_min(),
                                     1.0000001, -1.0000001, 1.5000001};
  if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) {
    return kExtremes[std::uniform_int_distribution<std::size_t>(0, std::size(kExtremes) - 1)(rng)];
  }
  return std::uniform_real_distribution<double>(-ordinary_scale, ordinary_scale)(rng);
}

// Whatever went in, a command that exists is finite and within the input limits.
void expectCommandWithinLimits(const cbmpc_controller* c, const cbmpc_settings& s,
                               const std::string& what) {
  double u[3] = {kNaN, kNaN, kNaN};
  if (cbmpc_get_command(c, u) != CBMPC_OK) return;  // no result yet (a refused first call)
  for (int d = 0; d < 3; ++d) {
    ASSERT_TRUE(std::isfinite(u[d])) << what << " channel " << d;
    ASSERT_LE(std::abs(u[d]), s.input_limit[d]) << what << " channel " << d << ": " << u[d];
  }
}

TEST(CapiProperty, EveryCommandIsFiniteAndWithinTheInputLimitsForAnyInput) {
  cbmpc_settings s = testSettings();
  s.max_solve_time = 0.05;  // the property holds whatever the budget does
  Handle c = create(s);
  std::mt19937 rng(20261217);
  const int n = s.horizon_steps;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> points(2 * std::uniform_int_distribution<int>(0, 6)(rng));
    for (double& v : points) v = drawValue(rng, 2.0);
    cbmpc_step_input in = stepInput(drawValue(rng, 80.0));
    in.wrench[1] = drawValue(rng, 80.0);
    in.wrench[2] = drawValue(rng, 20.0);
    for (double& v : in.velocity) v = drawValue(rng, 1.2);
    in.points = points.empty() ? nullptr : points.data();
    in.n_points = points.size() / 2;
    cbmpc_step(c.get(), &in);
    expectCommandWithinLimits(c.get(), s, "step " + std::to_string(trial));

    std::vector<double> reference = arcReference(n);
    if (trial % 3 == 0) {
      for (double& v : reference) v = drawValue(rng, 3.0);
    }
    cbmpc_problem p = arcProblem(reference, points);
    for (double& v : p.previous_input) v = drawValue(rng, 1.2);
    for (double& v : p.previous_input2) v = drawValue(rng, 1.2);
    cbmpc_solve_problem(c.get(), &p);
    expectCommandWithinLimits(c.get(), s, "solve_problem " + std::to_string(trial));
    std::vector<double> u(3 * static_cast<std::size_t>(n), kNaN);
    if (cbmpc_get_plan(c.get(), u.data(), u.size()) == CBMPC_OK) {
      for (std::size_t k = 0; k < u.size(); ++k) {
        ASSERT_TRUE(std::isfinite(u[k])) << "plan entry " << k << ", trial " << trial;
        ASSERT_LE(std::abs(u[k]), s.input_limit[k % 3])
            << "plan entry " << k << ", trial " << trial << ": " << std::setprecision(17) << u[k]
            << " " << cbmpc_outcome_string(info(c.get()).outcome) << " "
            << cbmpc_fallback_reason_string(info(c.get()).fallback_reason);
      }
    }
  }
}

TEST(CapiProperty, BrakingFromAHistoryBeyondTheLimitsStartsAtTheLimits) {
  const cbmpc_settings s = testSettings();
  Handle c = create(s);
  const int n = s.horizon_steps;
  const std::vector<double> reference(3 * static_cast<std::size_t>(n + 1), 0.0);
  const std::vector<double> points;
  cbmpc_problem p = arcProblem(reference, points);
  p.previous_input[0] = 1e10;
  p.previous_input2[0] = 1e10;
  p.previous_input[1] = p.previous_input2[1] = 0.0;
  p.previous_input[2] = p.previous_input2[2] = 0.0;
  cbmpc_solve_problem(c.get(), &p);
  double u[3];
  ASSERT_EQ(cbmpc_get_command(c.get(), u), CBMPC_OK);
  EXPECT_LE(u[0], s.input_limit[0]);
  EXPECT_GE(u[0], s.input_limit[0] - s.braking_deceleration[0] * s.step_time - 1e-9)
      << "the walker, at most at its limit, slows down from there";
}

TEST(CapiSolveProblem, LeavesAFreshHandlesHistoryAtRest) {
  Handle solved = create();
  Handle fresh = create();
  const std::vector<double> reference = arcReference(20);
  const std::vector<double> points = {1.5, 0.0};
  const cbmpc_problem p = arcProblem(reference, points);
  ASSERT_EQ(cbmpc_solve_problem(solved.get(), &p), CBMPC_OK) << cbmpc_last_error(solved.get());

  const std::vector<double> wall = {1.0, -0.3, 1.0, 0.0, 1.0, 0.3};
  const cbmpc_step_input in = stepInput(kPush, nullptr, wall);
  ASSERT_EQ(cbmpc_step(solved.get(), &in), CBMPC_OK) << cbmpc_last_error(solved.get());
  ASSERT_EQ(cbmpc_step(fresh.get(), &in), CBMPC_OK) << cbmpc_last_error(fresh.get());
  const cbmpc_step_info a = info(solved.get());
  const cbmpc_step_info b = info(fresh.get());
  EXPECT_EQ(a.outcome, b.outcome);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(a.command[d], b.command[d], 1e-12) << "channel " << d;
  }
  const std::vector<double> ua = plan(solved.get(), 20);
  const std::vector<double> ub = plan(fresh.get(), 20);
  double worst = 0.0;
  for (std::size_t k = 0; k < ua.size(); ++k) worst = std::max(worst, std::abs(ua[k] - ub[k]));
  EXPECT_LE(worst, 1e-12) << "largest plan difference from a fresh handle's";
}

TEST(CapiSolveProblem, LeavesARunningHandlesHistoryAlone) {
  Handle solved = create();
  Handle plain = create();
  driveForward(solved.get(), 4);
  const std::vector<double> last = driveForward(plain.get(), 4);
  const std::vector<double> reference = arcReference(20);
  const std::vector<double> no_points;
  const cbmpc_problem p = arcProblem(reference, no_points);
  ASSERT_EQ(cbmpc_solve_problem(solved.get(), &p), CBMPC_OK) << cbmpc_last_error(solved.get());
  const cbmpc_step_input in = stepInput(kPush, last.data());
  ASSERT_EQ(cbmpc_step(solved.get(), &in), CBMPC_OK);
  ASSERT_EQ(cbmpc_step(plain.get(), &in), CBMPC_OK);
  const cbmpc_step_info a = info(solved.get());
  const cbmpc_step_info b = info(plain.get());
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(a.command[d], b.command[d], 1e-12) << "channel " << d;
  }
}

TEST(CapiSolveProblem, TooManyPointsAndNonFiniteWarmStartAreRefused) {
  Handle c = create();
  const std::vector<double> reference = arcReference(20);
  std::vector<double> points(2 * 21, 5.0);
  cbmpc_problem p = arcProblem(reference, points);
  EXPECT_EQ(cbmpc_solve_problem(c.get(), &p), CBMPC_ERROR_TOO_MANY_POINTS);
  EXPECT_STRNE(cbmpc_last_error(c.get()), "");
  std::vector<double> warm(3 * 20, 0.0);
  warm[7] = kNaN;
  p.n_points = 0;
  p.warm_start = warm.data();
  EXPECT_EQ(cbmpc_solve_problem(c.get(), &p), CBMPC_ERROR_INVALID_INPUT);
  EXPECT_STRNE(cbmpc_last_error(c.get()), "");
}

// ---- allocation: "every allocation happens in cbmpc_create()" ------------------------------

// Operator-new calls made by `body`.
template <typename F>
long allocationsOf(F&& body) {
  g_allocations.store(0);
  g_count_allocations.store(true);
  body();
  g_count_allocations.store(false);
  return g_allocations.load();
}

TEST(CapiAllocation, StepsGettersAndResetAllocateNothingAfterCreate) {
  cbmpc_settings s = testSettings();
  Handle c = create(s);
  const std::vector<double> wall = {1.0, -0.3, 1.0, 0.0, 1.0, 0.3};
  std::vector<double> u(60), states(63), slack(20);
  std::vector<int> faces(60);
  cbmpc_step_info i;
  double velocity[3] = {0.0, 0.0, 0.0};
  auto loop = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      const cbmpc_step_input in = stepInput(kPush, velocity, wall);
      cbmpc_step(c.get(), &in);
      cbmpc_get_command(c.get(), velocity);
    }
  };
  EXPECT_EQ(allocationsOf([&] { loop(1); }), 0) << "first step";
  EXPECT_EQ(allocationsOf([&] { loop(10); }), 0) << "10 steady steps";
  EXPECT_EQ(allocationsOf([&] {
              cbmpc_get_step_info(c.get(), &i);
              cbmpc_get_plan(c.get(), u.data(), u.size());
              cbmpc_get_predicted_states(c.get(), states.data(), states.size());
              cbmpc_get_reference(c.get(), states.data(), states.size());
              cbmpc_get_slack(c.get(), slack.data(), slack.size());
              cbmpc_get_active_faces(c.get(), faces.data(), faces.size());
            }),
            0)
      << "getters";
  EXPECT_EQ(allocationsOf([&] {
              cbmpc_reset(c.get());
              velocity[0] = velocity[1] = velocity[2] = 0.0;
              loop(1);
            }),
            0)
      << "reset and the step after it";
  EXPECT_EQ(allocationsOf([&] {
              const cbmpc_step_input bad = stepInput(kNaN, velocity, wall);
              cbmpc_step(c.get(), &bad);
            }),
            0)
      << "an invalid-input step (braking must not depend on the heap)";
}

// ---- (h) reset --------------------------------------------------------------------------------

TEST(CapiReset, ReturnsToRest) {
  Handle used = create();
  Handle fresh = create();
  const std::vector<double> moving = driveForward(used.get(), 6);
  ASSERT_GT(moving[0], 0.1);
  ASSERT_EQ(cbmpc_reset(used.get()), CBMPC_OK);
  expectNoResult(used.get());
  EXPECT_STREQ(cbmpc_last_error(used.get()), "");

  const cbmpc_step_input in = stepInput(kPush);
  ASSERT_EQ(cbmpc_step(used.get(), &in), CBMPC_OK);
  ASSERT_EQ(cbmpc_step(fresh.get(), &in), CBMPC_OK);
  const cbmpc_step_info a = info(used.get());
  const cbmpc_step_info b = info(fresh.get());
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(a.command[d], b.command[d], 1e-12) << d;
  EXPECT_LT(a.command[0], 0.5 * moving[0]) << "a reset walker starts from rest, not at speed";

  // Braking after a reset starts from rest too: nothing left to brake.
  ASSERT_EQ(cbmpc_reset(used.get()), CBMPC_OK);
  const cbmpc_step_input bad = stepInput(kNaN);
  ASSERT_EQ(cbmpc_step(used.get(), &bad), CBMPC_ERROR_INVALID_INPUT);
  const cbmpc_step_info braked = info(used.get());
  for (int d = 0; d < 3; ++d) EXPECT_EQ(braked.command[d], 0.0) << d;
}

// ---- (i) a point inside the footprint ---------------------------------------------------------

TEST(CapiIntrusion, PointInsideIsCountedAndNotDrivenDeeper) {
  Handle c = create();
  const std::vector<double> inside = {0.40, 0.0};  // 5 cm inside the front face (a = 0.45)
  const cbmpc_step_input push = stepInput(kPush, nullptr, inside);
  ASSERT_EQ(cbmpc_step(c.get(), &push), CBMPC_OK) << cbmpc_last_error(c.get());
  const cbmpc_step_info i = info(c.get());
  EXPECT_NE(i.outcome, CBMPC_OUTCOME_FALLBACK) << cbmpc_fallback_reason_string(i.fallback_reason);
  EXPECT_EQ(i.intrusions, 1);
  EXPECT_NEAR(i.min_clearance, -0.05, 1e-12) << "minus the penetration depth";
  EXPECT_LE(i.command[0], 1e-6) << "pushing forward must not drive the front face onto it";
  // Nowhere along the plan is the point deeper than it started.
  EXPECT_GE(i.min_predicted_barrier, -0.05 - 1e-6);
}

TEST(CapiIntrusion, MovingAwayFromAPointInsideIsAllowed) {
  Handle c = create();
  const std::vector<double> inside = {0.40, 0.0};
  const cbmpc_step_input pull = stepInput(-kPush, nullptr, inside);
  ASSERT_EQ(cbmpc_step(c.get(), &pull), CBMPC_OK) << cbmpc_last_error(c.get());
  const cbmpc_step_info i = info(c.get());
  EXPECT_NE(i.outcome, CBMPC_OUTCOME_FALLBACK) << cbmpc_fallback_reason_string(i.fallback_reason);
  EXPECT_EQ(i.intrusions, 1);
  EXPECT_LT(i.command[0], -1e-3) << "backing away from the point is an escape, not a freeze";
}

}  // namespace

// ---- step message -------------------------------------------------------------------------------

TEST(CapiStepMessage, SaysWhyItBrakedAndIsEmptyOtherwise) {
  EXPECT_STREQ(cbmpc_step_message(nullptr), "controller is NULL");
  Handle c = create();
  EXPECT_STREQ(cbmpc_step_message(c.get()), "") << "before any step";
  const cbmpc_step_input good = stepInput(kPush);
  ASSERT_EQ(cbmpc_step(c.get(), &good), CBMPC_OK);
  EXPECT_STREQ(cbmpc_step_message(c.get()), "");
  const cbmpc_step_input bad = stepInput(kNaN);
  ASSERT_EQ(cbmpc_step(c.get(), &bad), CBMPC_ERROR_INVALID_INPUT);
  EXPECT_NE(std::string(cbmpc_step_message(c.get())).find("wrench"), std::string::npos);
}
