// Settings: defaults are the paper's Table II, validate() reports every invalid field under its
// own key (NaN, infinity, sign and range), and describe() joins the reports.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <limits>
#include <string>
#include <vector>

#include "finite_difference.h"
#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/settings_fields.h"

using iwander_cbmpc::CbmpcSettings;
using iwander_cbmpc::SettingsViolation;
using iwander_cbmpc::VariableAdmittanceSettings;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// A key names a field when it is the field's key, or the field's key followed by an index
// ("ocp.weight_jerk[2]"); "ocp.weight_j" must not name "ocp.weight_jerk".
static bool namesField(const std::string& key, const std::string& field) {
  if (key.compare(0, field.size(), field) != 0) return false;
  return key.size() == field.size() || key[field.size()] == '[';
}

static std::string keysOf(const std::vector<SettingsViolation>& v) {
  std::string out;
  for (const auto& e : v) out += "\n  " + e.key + ": " + e.message;
  return out;
}

// One invalid setting: which field, which value (for the failure message), how to apply it.
struct Mutation {
  std::string field;
  std::string value;
  std::function<void(CbmpcSettings&)> apply;
};

using DoubleRef = std::function<double&(CbmpcSettings&)>;
using VectorRef = std::function<Eigen::Vector3d&(CbmpcSettings&)>;
using IntRef = std::function<int&(CbmpcSettings&)>;

// Accessor of a field two levels down, e.g. field(&CbmpcSettings::ocp, &OcpSettings::step_s).
template <typename Group, typename T>
static std::function<T&(CbmpcSettings&)> field(Group CbmpcSettings::*group, T Group::*member) {
  return [group, member](CbmpcSettings& s) -> T& { return (s.*group).*member; };
}

enum class Sign { kPositive, kNonNegative, kAnyFinite };

static void addDouble(std::vector<Mutation>& out, const std::string& key, const DoubleRef& ref,
                      Sign sign, const std::string& where = "") {
  std::vector<std::pair<std::string, double>> bad = {{"NaN", kNaN}, {"+inf", kInf}, {"-inf", -kInf}};
  if (sign != Sign::kAnyFinite) {
    bad.push_back({"-1", -1.0});
    bad.push_back({"-1e-9", -1e-9});
  }
  if (sign == Sign::kPositive) bad.push_back({"0", 0.0});
  for (const auto& [name, value] : bad) {
    const double v = value;
    out.push_back({key, name + where, [ref, v](CbmpcSettings& s) { ref(s) = v; }});
  }
}

static void addVector(std::vector<Mutation>& out, const std::string& key, const VectorRef& ref,
                      Sign sign) {
  for (int d = 0; d < 3; ++d) {
    addDouble(
        out, key, [ref, d](CbmpcSettings& s) -> double& { return ref(s)[d]; }, sign,
        " at [" + std::to_string(d) + "]");
  }
}

static void addInt(std::vector<Mutation>& out, const std::string& key, const IntRef& ref,
                   const std::vector<int>& bad) {
  for (int v : bad) {
    out.push_back({key, std::to_string(v), [ref, v](CbmpcSettings& s) { ref(s) = v; }});
  }
}

static std::vector<Mutation> invalidMutations() {
  using iwander_cbmpc::AdmittanceSettings;
  using iwander_cbmpc::BrakingSettings;
  using iwander_cbmpc::FootprintSettings;
  using iwander_cbmpc::OcpSettings;
  using iwander_cbmpc::SolverSettings;
  using S = CbmpcSettings;
  const Sign pos = Sign::kPositive;
  const Sign nonneg = Sign::kNonNegative;
  constexpr int kIntMin = std::numeric_limits<int>::min();
  constexpr int kIntMax = std::numeric_limits<int>::max();
  std::vector<Mutation> m;
  addVector(m, "admittance.mass", field(&S::admittance, &AdmittanceSettings::mass), pos);
  addVector(m, "admittance.damping", field(&S::admittance, &AdmittanceSettings::damping), pos);
  addDouble(m, "footprint.half_length", field(&S::footprint, &FootprintSettings::half_length),
            pos);
  addDouble(m, "footprint.half_width", field(&S::footprint, &FootprintSettings::half_width), pos);
  // A horizon needs at least one step; a million steps is no usable horizon at 10 Hz.
  addInt(m, "ocp.horizon_steps", field(&S::ocp, &OcpSettings::horizon_steps),
         {0, -1, -20, 1000000, kIntMax, kIntMin});
  addDouble(m, "ocp.step_s", field(&S::ocp, &OcpSettings::step_s), pos);
  addVector(m, "ocp.weight_tracking", field(&S::ocp, &OcpSettings::weight_tracking), pos);
  addVector(m, "ocp.weight_effort", field(&S::ocp, &OcpSettings::weight_effort), pos);
  addVector(m, "ocp.weight_jerk", field(&S::ocp, &OcpSettings::weight_jerk), nonneg);
  addDouble(m, "ocp.cbf_rate", field(&S::ocp, &OcpSettings::cbf_rate), pos);
  addVector(m, "ocp.input_limit", field(&S::ocp, &OcpSettings::input_limit), pos);
  addDouble(m, "ocp.slack_weight_linear", field(&S::ocp, &OcpSettings::slack_weight_linear),
            nonneg);
  // Zero is not probed for rho_2: whether a purely linear slack penalty is allowed is a design
  // choice; a negative or NaN weight never is.
  addDouble(m, "ocp.slack_weight_quadratic",
            field(&S::ocp, &OcpSettings::slack_weight_quadratic), nonneg);
  addInt(m, "ocp.max_obstacles", field(&S::ocp, &OcpSettings::max_obstacles),
         {-1, -100, 1000000, kIntMin});
  addDouble(m, "ocp.safety_margin", field(&S::ocp, &OcpSettings::safety_margin), nonneg);
  for (int v : {-1, 2, 100}) {
    m.push_back({"ocp.row_face", std::to_string(v), [v](CbmpcSettings& s) {
                   s.ocp.row_face = static_cast<iwander_cbmpc::RowFace>(v);
                 }});
  }
  addDouble(m, "ocp.corner_face_margin", field(&S::ocp, &OcpSettings::corner_face_margin),
            nonneg);
  addDouble(m, "ocp.near_end_beam_angle", field(&S::ocp, &OcpSettings::near_end_beam_angle),
            nonneg);
  m.push_back({"ocp.near_end_beam_angle", "0.8 (> pi/4)",
               [](CbmpcSettings& s) { s.ocp.near_end_beam_angle = 0.8; }});
  for (const char* key : {"ocp.effort_term", "ocp.jerk_term"}) {
    for (int v : {-1, 2, 7}) {
      const std::string k = key;
      m.push_back({k, std::to_string(v), [k, v](CbmpcSettings& s) {
                     auto& term = k == "ocp.effort_term" ? s.ocp.effort_term : s.ocp.jerk_term;
                     term = static_cast<iwander_cbmpc::InputPenalty>(v);
                   }});
    }
  }
  addDouble(m, "ocp.yaw_band", field(&S::ocp, &OcpSettings::yaw_band), Sign::kAnyFinite);
  addDouble(m, "solver.inner_constraint_tolerance",
            field(&S::solver, &SolverSettings::inner_constraint_tolerance), pos);
  addDouble(m, "solver.feasibility_tolerance",
            field(&S::solver, &SolverSettings::feasibility_tolerance), pos);
  // The back-off is a margin of m/s on each row; beyond 0.1 m/s it would visibly slow the walker.
  addDouble(m, "solver.constraint_backoff",
            field(&S::solver, &SolverSettings::constraint_backoff), nonneg);
  for (double v : {0.5, 0.1 + 1e-9, 10.0}) {
    m.push_back({"solver.constraint_backoff", std::to_string(v),
                 [v](CbmpcSettings& s) { s.solver.constraint_backoff = v; }});
  }
  addDouble(m, "solver.relative_cost_tolerance",
            field(&S::solver, &SolverSettings::relative_cost_tolerance), pos);
  addInt(m, "solver.max_inner_iterations",
         field(&S::solver, &SolverSettings::max_inner_iterations), {0, -1, kIntMin});
  addInt(m, "solver.max_outer_iterations",
         field(&S::solver, &SolverSettings::max_outer_iterations), {0, -1, kIntMin});
  addDouble(m, "solver.max_solve_time_s", field(&S::solver, &SolverSettings::max_solve_time_s),
            pos);
  addDouble(m, "solver.working_set_margin",
            field(&S::solver, &SolverSettings::working_set_margin), nonneg);
  for (double v : {0.0, -0.5, 1.0 + 1e-9, 2.0, kNaN, kInf}) {
    m.push_back({"solver.bound_activation_ratio", std::to_string(v),
                 [v](CbmpcSettings& s) { s.solver.bound_activation_ratio = v; }});
  }
  addVector(m, "braking.deceleration", field(&S::braking, &BrakingSettings::deceleration), pos);
  addVector(m, "braking.jerk", field(&S::braking, &BrakingSettings::jerk), pos);
  return m;
}

// ---- defaults -------------------------------------------------------------------------------

TEST(Settings, DefaultsAreTableTwo) {
  const CbmpcSettings s;
  EXPECT_VEC_NEAR(s.admittance.mass, Eigen::Vector3d(20.0, 20.0, 20.0), 0.0);
  EXPECT_VEC_NEAR(s.admittance.damping, Eigen::Vector3d(20.0, 20.0, 20.0), 0.0);
  EXPECT_EQ(s.ocp.horizon_steps, 20);
  EXPECT_DOUBLE_EQ(s.ocp.step_s, 0.1);
  EXPECT_VEC_NEAR(s.ocp.weight_tracking, Eigen::Vector3d(15.0, 15.0, 45.0), 0.0);
  EXPECT_VEC_NEAR(s.ocp.weight_effort, Eigen::Vector3d(25.0, 25.0, 50.0), 0.0);
  EXPECT_VEC_NEAR(s.ocp.weight_jerk, Eigen::Vector3d(0.1, 0.1, 0.3), 0.0);
  EXPECT_DOUBLE_EQ(s.ocp.cbf_rate, 1.0);
  EXPECT_DOUBLE_EQ(s.footprint.half_length, 0.45);  // L = 0.9 m
  EXPECT_DOUBLE_EQ(s.footprint.half_width, 0.40);   // W = 0.8 m
  EXPECT_EQ(s.ocp.max_obstacles, 20);               // N_obs
}

TEST(Settings, VariableAdmittanceDefaultsAreTableTwo) {
  const VariableAdmittanceSettings s;
  EXPECT_DOUBLE_EQ(s.max_extra_damping, 400.0);
  EXPECT_DOUBLE_EQ(s.activation_distance, 0.8);
  EXPECT_DOUBLE_EQ(s.saturation_distance, 0.1);
  EXPECT_TRUE(iwander_cbmpc::validate(s).empty()) << keysOf(iwander_cbmpc::validate(s));
}

TEST(Settings, DefaultsAreValid) {
  const auto v = CbmpcSettings{}.validate();
  EXPECT_TRUE(v.empty()) << keysOf(v);
}

// ---- validate -------------------------------------------------------------------------------

TEST(Settings, EachInvalidFieldIsReportedUnderItsOwnKey) {
  const auto mutations = invalidMutations();
  ASSERT_GT(mutations.size(), 150u);  // the table above, not an accidentally empty list
  for (const Mutation& m : mutations) {
    CbmpcSettings s;
    m.apply(s);
    const auto v = s.validate();
    ASSERT_EQ(v.size(), 1u) << m.field << " = " << m.value << keysOf(v);
    EXPECT_TRUE(namesField(v[0].key, m.field))
        << m.field << " = " << m.value << " reported as " << v[0].key;
    EXPECT_FALSE(v[0].message.empty()) << m.field << " = " << m.value;
  }
}

// The hand-written mutations above and the field table name the same settings: a row added to
// the table without a hand check here, or a check of a setting the table lost, fails.
TEST(Settings, TheMutationsCoverEveryRowOfTheFieldTable) {
  std::set<std::string> probed;
  for (const Mutation& m : invalidMutations()) probed.insert(m.field);
  std::set<std::string> table;
  for (const auto& f : iwander_cbmpc::cbmpcSettingsFields()) {
    EXPECT_TRUE(table.insert(f.spec.key).second) << "key twice: " << f.spec.key;
  }
  EXPECT_EQ(probed, table);
}

// Each row reaches its own member: writing one component through the table changes what
// validate() reports under that key and nothing else, and reads back.
TEST(Settings, EachFieldTableRowReachesItsOwnMember) {
  for (const auto& f : iwander_cbmpc::cbmpcSettingsFields()) {
    for (int i = 0; i < f.spec.size; ++i) {
      CbmpcSettings s;
      f.set(s, i, kNaN);
      const auto v = s.validate();
      ASSERT_EQ(v.size(), 1u) << f.spec.key << keysOf(v);
      const std::string key =
          std::string(f.spec.key) + (f.spec.size > 1 ? "[" + std::to_string(i) + "]" : "");
      EXPECT_EQ(v[0].key, key);
      if (f.spec.type == iwander_cbmpc::FieldType::kReal) {
        f.set(s, i, 0.0625);
        EXPECT_EQ(f.get(s, i), 0.0625) << key;
      } else {
        f.set(s, i, f.spec.lower);
        EXPECT_EQ(f.get(s, i), f.spec.lower) << key;
        EXPECT_TRUE(s.validate().empty()) << key << keysOf(s.validate());
      }
    }
  }
}

TEST(Settings, FieldTableRangesAndNames) {
  const auto* steps = iwander_cbmpc::findCbmpcSettingsField("ocp.horizon_steps");
  ASSERT_NE(steps, nullptr);
  EXPECT_EQ(iwander_cbmpc::rangeText(steps->spec), "[2, 200]");
  const auto* ratio = iwander_cbmpc::findCbmpcSettingsField("solver.bound_activation_ratio");
  ASSERT_NE(ratio, nullptr);
  EXPECT_EQ(iwander_cbmpc::rangeText(ratio->spec), "(0, 1]");
  const auto* face = iwander_cbmpc::findCbmpcSettingsField("ocp.row_face");
  ASSERT_NE(face, nullptr);
  EXPECT_EQ(iwander_cbmpc::rangeText(face->spec), "largest_value | largest_row");
  EXPECT_EQ(iwander_cbmpc::choiceIndex(face->spec, "largest_row"), 1);
  EXPECT_EQ(iwander_cbmpc::choiceIndex(face->spec, "largest"), -1);
  EXPECT_EQ(iwander_cbmpc::valueText(face->spec, 1.0), "largest_row");
  EXPECT_EQ(iwander_cbmpc::findCbmpcSettingsField("ocp.step"), nullptr);
  // A fractional value of an integer setting is no value of it.
  CbmpcSettings s;
  steps->set(s, 0, 20.0);
  std::vector<SettingsViolation> v;
  iwander_cbmpc::checkField(steps->spec, 0, 20.5, v);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].message, "is 20.5, must be an integer in [2, 200] [steps]");
}

TEST(Settings, BoundaryValuesThatAreValid) {
  // Zero is a legitimate choice where the field only has to be non-negative.
  CbmpcSettings s;
  s.ocp.weight_jerk.setZero();           // no jerk penalty
  s.ocp.slack_weight_linear = 0.0;       // purely quadratic slack penalty
  s.ocp.max_obstacles = 0;               // no points enter the OCP
  s.solver.working_set_margin = 0.0;     // only violated rows enter the working set
  s.solver.bound_activation_ratio = 1.0;
  s.ocp.horizon_steps = 2;
  s.solver.constraint_backoff = 0.0;     // plain NLopt tolerance
  EXPECT_TRUE(s.validate().empty()) << keysOf(s.validate());
  s.solver.constraint_backoff = 0.1;
  EXPECT_TRUE(s.validate().empty()) << keysOf(s.validate());
}

TEST(Settings, SeveralInvalidFieldsGiveSeveralViolations) {
  CbmpcSettings s;
  s.ocp.horizon_steps = 0;
  s.ocp.step_s = kNaN;
  s.footprint.half_width = -0.4;
  s.braking.jerk[2] = 0.0;
  s.solver.bound_activation_ratio = 3.0;
  const auto v = s.validate();
  ASSERT_EQ(v.size(), 5u) << keysOf(v);
  for (const std::string key : {"ocp.horizon_steps", "ocp.step_s", "footprint.half_width",
                                  "braking.jerk", "solver.bound_activation_ratio"}) {
    int hits = 0;
    for (const auto& e : v) hits += namesField(e.key, key) ? 1 : 0;
    EXPECT_EQ(hits, 1) << key << keysOf(v);
  }
}

TEST(Settings, EveryComponentOfAVectorIsReported) {
  CbmpcSettings s;
  s.admittance.mass = Eigen::Vector3d(kNaN, -1.0, 0.0);
  const auto v = s.validate();
  ASSERT_EQ(v.size(), 3u) << keysOf(v);
  for (const auto& e : v) EXPECT_TRUE(namesField(e.key, "admittance.mass")) << e.key;
}

TEST(Settings, VariableAdmittanceInvalidFieldsAreReported) {
  VariableAdmittanceSettings s;
  s.max_extra_damping = -1.0;
  auto v = iwander_cbmpc::validate(s);
  ASSERT_EQ(v.size(), 1u) << keysOf(v);
  EXPECT_NE(v[0].key.find("max_extra_damping"), std::string::npos) << v[0].key;

  s = VariableAdmittanceSettings{};
  s.admittance.damping[1] = kNaN;
  v = iwander_cbmpc::validate(s);
  ASSERT_EQ(v.size(), 1u) << keysOf(v);
  EXPECT_NE(v[0].key.find("damping"), std::string::npos) << v[0].key;

  // The ramp needs d_0 > d_min; equal distances would divide by zero.
  s = VariableAdmittanceSettings{};
  s.activation_distance = 0.1;
  v = iwander_cbmpc::validate(s);
  ASSERT_FALSE(v.empty());
  bool named = false;
  for (const auto& e : v) {
    named = named || e.key.find("distance") != std::string::npos;
  }
  EXPECT_TRUE(named) << keysOf(v);
}

// ---- describe -------------------------------------------------------------------------------

TEST(Settings, DescribeOfNothingIsEmpty) { EXPECT_EQ(iwander_cbmpc::describe({}), ""); }

TEST(Settings, DescribeJoinsKeyColonMessageWithSemicolons) {
  // The format documented in settings.h: "key: message" joined by "; ".
  const std::vector<SettingsViolation> v = {{"ocp.step_s", "is nan, must be > 0"},
                                            {"braking.jerk[2]", "is 0, must be > 0"}};
  EXPECT_EQ(iwander_cbmpc::describe(v),
            "ocp.step_s: is nan, must be > 0; braking.jerk[2]: is 0, must be > 0");
  EXPECT_EQ(iwander_cbmpc::describe({v[0]}), "ocp.step_s: is nan, must be > 0");
}

TEST(Settings, DescribeMentionsEveryViolation) {
  CbmpcSettings s;
  s.ocp.cbf_rate = -1.0;
  s.solver.max_outer_iterations = 0;
  const auto v = s.validate();
  ASSERT_EQ(v.size(), 2u) << keysOf(v);
  const std::string text = iwander_cbmpc::describe(v);
  for (const auto& e : v) {
    EXPECT_NE(text.find(e.key), std::string::npos) << text;
    EXPECT_NE(text.find(e.message), std::string::npos) << text;
  }
  EXPECT_NE(text.find("; "), std::string::npos) << text;
}

TEST(Settings, RowFaceNamesRoundTripAndNothingElseParses) {
  using iwander_cbmpc::RowFace;
  for (RowFace rule : {RowFace::kLargestValue, RowFace::kLargestRow}) {
    RowFace parsed = rule == RowFace::kLargestRow ? RowFace::kLargestValue : RowFace::kLargestRow;
    ASSERT_TRUE(iwander_cbmpc::parseRowFace(iwander_cbmpc::toString(rule), parsed));
    EXPECT_EQ(parsed, rule);
  }
  EXPECT_STREQ(iwander_cbmpc::toString(RowFace::kLargestRow), "largest_row");
  EXPECT_STREQ(iwander_cbmpc::toString(RowFace::kLargestValue), "largest_value");
  RowFace untouched = RowFace::kLargestRow;
  for (const char* bad : {"", "largest", "Largest_Row", "largest_row ", "1", "unknown"}) {
    EXPECT_FALSE(iwander_cbmpc::parseRowFace(bad, untouched)) << '"' << bad << '"';
    EXPECT_EQ(untouched, RowFace::kLargestRow);
  }
}
