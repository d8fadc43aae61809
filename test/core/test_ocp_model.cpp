// The OCP model of paper Eq. (12): cost against an independent naive evaluation of the formula
// in ocp_model.h, its gradients and the chained CBF row gradients against central finite
// differences through the rollout, and the exact violation measure on hand-built cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "finite_difference.h"
#include "iwander_cbmpc/core/admittance_reference.h"
#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/kinematics.h"
#include "iwander_cbmpc/core/ocp_model.h"

using iwander_cbmpc::FootprintSettings;
using iwander_cbmpc::Input;
using iwander_cbmpc::InputSequence;
using iwander_cbmpc::kFaceCount;
using iwander_cbmpc::OcpData;
using iwander_cbmpc::OcpModel;
using iwander_cbmpc::OcpSettings;
using iwander_cbmpc::Point2;
using iwander_cbmpc::Rollout;
using iwander_cbmpc::State;
using iwander_cbmpc::StateTrajectory;

constexpr double kTol = 1e-12;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

static OcpModel defaultModel() { return OcpModel(OcpSettings{}, FootprintSettings{}); }

static OcpModel shortModel(int horizon) {
  OcpSettings ocp;
  ocp.horizon_steps = horizon;
  return OcpModel(ocp, FootprintSettings{});
}

static Rollout rolloutOf(const OcpModel& model, const InputSequence& u) {
  Rollout r;
  model.computeRollout(u, r);
  return r;
}

static InputSequence randomInputs(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> lin(-0.8, 0.8);
  std::uniform_real_distribution<double> ang(-1.2, 1.2);
  InputSequence u;
  for (int k = 0; k < n; ++k) u.push_back(Input(lin(rng), lin(rng), ang(rng)));
  return u;
}

// A random reference x_ref_0 = 0, x_ref_1..N anywhere within a metre and a radian, random
// history and a few points around the robot.
static OcpData randomData(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  OcpData data;
  data.reference.assign(static_cast<std::size_t>(n) + 1, State::Zero());
  for (int k = 1; k <= n; ++k) data.reference[k] = State(uni(rng), uni(rng), uni(rng));
  data.previous_input = Input(0.5 * uni(rng), 0.5 * uni(rng), uni(rng));
  data.previous_input2 = Input(0.5 * uni(rng), 0.5 * uni(rng), uni(rng));
  return data;
}

// J(u, s) written out term by term from the header, with its own rollout (plain cos/sin) and
// its own indexing of the history, sharing nothing with the implementation but the settings.
static double naiveCost(const OcpSettings& ocp, const OcpData& data, const InputSequence& u,
                        const std::vector<double>& slack) {
  const int n = ocp.horizon_steps;
  const double t = ocp.step_s;
  std::vector<double> px(n + 1, 0.0), py(n + 1, 0.0), pth(n + 1, 0.0);
  for (int k = 0; k < n; ++k) {
    const double c = std::cos(pth[k]);
    const double s = std::sin(pth[k]);
    px[k + 1] = px[k] + t * (c * u[k][0] - s * u[k][1]);
    py[k + 1] = py[k] + t * (s * u[k][0] + c * u[k][1]);
    pth[k + 1] = pth[k] + t * u[k][2];
  }
  double tracking = 0.0;
  for (int k = 1; k <= n; ++k) {
    const double e[3] = {px[k] - data.reference[k][0], py[k] - data.reference[k][1],
                         pth[k] - data.reference[k][2]};
    for (int d = 0; d < 3; ++d) tracking += ocp.weight_tracking[d] * e[d] * e[d];
  }
  // u at index i >= -2: the plan for i >= 0, the applied history for i = -1, -2; minus, for
  // the jerk's deviation form, the reference's input (its start velocity before k = 0).
  const bool jerk_deviation =
      data.jerk_term == iwander_cbmpc::InputPenalty::kReferenceDeviation &&
      static_cast<int>(data.reference_inputs.size()) == n;
  const auto at = [&](int i, int d) {
    const double applied =
        i >= 0 ? u[i][d] : (i == -1 ? data.previous_input[d] : data.previous_input2[d]);
    if (!jerk_deviation) return applied;
    return i >= 0 ? applied - data.reference_inputs[i][d] : 0.0;  // no deviation in the past
  };
  double effort = 0.0;
  double jerk = 0.0;
  for (int k = 0; k < n; ++k) {
    for (int d = 0; d < 3; ++d) {
      // The deviation form subtracts the reference's own input (ocp_model.h).
      const bool deviation = data.effort_term == iwander_cbmpc::InputPenalty::kReferenceDeviation &&
                             static_cast<int>(data.reference_inputs.size()) == n;
      const double e = u[k][d] - (deviation ? data.reference_inputs[k][d] : 0.0);
      effort += ocp.weight_effort[d] * e * e;
      const double j = (at(k, d) - 2.0 * at(k - 1, d) + at(k - 2, d)) / (t * t);
      jerk += ocp.weight_jerk[d] * j * j;
    }
  }
  double penalty = 0.0;
  for (double s : slack) {
    penalty += ocp.slack_weight_linear * s + ocp.slack_weight_quadratic * s * s;
  }
  return tracking + effort + jerk + penalty;
}

// ---- rollout --------------------------------------------------------------------------------

TEST(OcpModel, RolloutMatchesTheKinematicsAndCachesTheHeadings) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(3u);
  const InputSequence u = randomInputs(rng, model.horizon());
  const Rollout r = rolloutOf(model, u);
  StateTrajectory expected;
  iwander_cbmpc::rollout(u, model.step(), expected);
  ASSERT_EQ(r.states.size(), 21u);
  ASSERT_EQ(r.cos_theta.size(), 20u);
  ASSERT_EQ(r.sin_theta.size(), 20u);
  for (int k = 0; k <= model.horizon(); ++k) {
    EXPECT_VEC_NEAR(r.states[k], expected[k], kTol) << "k = " << k;
  }
  for (int k = 0; k < model.horizon(); ++k) {
    EXPECT_NEAR(r.cos_theta[k], std::cos(expected[k].z()), kTol) << "k = " << k;
    EXPECT_NEAR(r.sin_theta[k], std::sin(expected[k].z()), kTol) << "k = " << k;
  }
}

// ---- cost -----------------------------------------------------------------------------------

TEST(OcpModel, CostOfATwoStepCaseByHand) {
  // N = 2, T = 0.1, u = 0 so the robot stays at 0. Reference (1, 0, 0) at k = 1, 2:
  // tracking 2 * 15 * 1 = 30. History u_{-1} = (0.1, 0, 0), u_{-2} = 0:
  // jerk_0 = (0 - 0.2 + 0) / 0.01 = -20 -> 0.1 * 400 = 40; jerk_1 = (0 - 0 + 0.1) / 0.01 = 10
  // -> 0.1 * 100 = 10. Slack (0.01, 0): 1e4 * 0.01 + 1e4 * 1e-4 = 101.
  const OcpModel model = shortModel(2);
  OcpData data;
  data.reference = {State::Zero(), State(1.0, 0.0, 0.0), State(1.0, 0.0, 0.0)};
  data.previous_input = Input(0.1, 0.0, 0.0);
  const InputSequence u(2, Input::Zero());
  const Rollout r = rolloutOf(model, u);
  EXPECT_NEAR(model.cost(data, u, {}, r, nullptr, nullptr), 30.0 + 40.0 + 10.0, 1e-9);
  EXPECT_NEAR(model.cost(data, u, {0.01, 0.0}, r, nullptr, nullptr), 80.0 + 101.0, 1e-9);
  // Turning at u_0 = (0, 0, 0.2) then stopping: theta_1 = theta_2 = 0.02, so tracking gains
  // 2 * 45 * 0.02^2 = 0.036; effort 50 * 0.04 = 2; yaw jerk (0.2 / 0.01)^2 * 0.3 = 120 at k = 0
  // and (-0.4 / 0.01)^2 * 0.3 = 480 at k = 1.
  InputSequence turn(2, Input::Zero());
  turn[0].z() = 0.2;
  EXPECT_NEAR(model.cost(data, turn, {}, rolloutOf(model, turn), nullptr, nullptr),
              30.036 + 2.0 + 40.0 + 10.0 + 120.0 + 480.0, 1e-9);
}

TEST(OcpModel, CostMatchesANaiveEvaluationAtRandomInputs) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(17u);
  for (int trial = 0; trial < 8; ++trial) {
    const OcpData data = randomData(rng, model.horizon());
    const InputSequence u = randomInputs(rng, model.horizon());
    std::vector<double> slack(model.horizon());
    std::uniform_real_distribution<double> sd(0.0, 0.05);
    for (double& s : slack) s = sd(rng);
    const Rollout r = rolloutOf(model, u);
    const double expected_no_slack = naiveCost(model.settings(), data, u, {});
    const double expected = naiveCost(model.settings(), data, u, slack);
    EXPECT_NEAR(model.cost(data, u, {}, r, nullptr, nullptr), expected_no_slack,
                1e-12 * expected_no_slack)
        << "trial " << trial;
    EXPECT_NEAR(model.cost(data, u, slack, r, nullptr, nullptr), expected, 1e-12 * expected)
        << "trial " << trial;
  }
}

using iwander_cbmpc::InputPenalty;

// The data with the reference's inputs, its random start velocity and the chosen terms.
static OcpData withReferenceTerms(OcpData data, std::mt19937& rng, double step_s,
                                  InputPenalty effort, InputPenalty jerk) {
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  data.effort_term = effort;
  data.jerk_term = jerk;
  InputSequence velocities;
  for (std::size_t k = 1; k < data.reference.size(); ++k) {
    velocities.push_back(Input(uni(rng), uni(rng), uni(rng)));
  }
  iwander_cbmpc::referenceInputs(velocities, step_s, data.reference_inputs, data.reference);
  return data;
}

// Every combination with at least one deviation term.
static const std::pair<InputPenalty, InputPenalty> kDeviationTerms[] = {
    {InputPenalty::kReferenceDeviation, InputPenalty::kAbsolute},
    {InputPenalty::kAbsolute, InputPenalty::kReferenceDeviation},
    {InputPenalty::kReferenceDeviation, InputPenalty::kReferenceDeviation}};

TEST(OcpModel, ReferenceInputsAreTheModelVelocitiesInTheBodyFrame) {
  // By hand: N = 2, T = 0.1, the model's velocities at the ends of the steps (start frame)
  // (1, 0, 5 pi) and (0, 1, 0): poses (0,0,0) -> (0.1, 0, pi/2) -> (0.1, 0.1, pi/2); u_ref_0 is
  // the first velocity seen from heading 0, u_ref_1 the second from heading pi/2 (body +x).
  const InputSequence velocities{Input(1.0, 0.0, 5.0 * M_PI), Input(0.0, 1.0, 0.0)};
  InputSequence u;
  iwander_cbmpc::StateTrajectory poses;
  iwander_cbmpc::referenceInputs(velocities, 0.1, u, poses);
  ASSERT_EQ(u.size(), 2u);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_VEC_NEAR(u[0], Input(1.0, 0.0, 5.0 * M_PI), 1e-12);
  EXPECT_VEC_NEAR(u[1], Input(1.0, 0.0, 0.0), 1e-12);
  EXPECT_VEC_NEAR(poses[0], State::Zero(), 0.0);
  EXPECT_VEC_NEAR(poses[1], State(0.1, 0.0, M_PI / 2), 1e-12);
  EXPECT_VEC_NEAR(poses[2], State(0.1, 0.1, M_PI / 2), 1e-12);
}

TEST(OcpModel, ReferenceInputsRollOutOntoTheirPoses) {
  // Any velocities: the OCP's own rollout of u_ref is the reference's poses, so u = u_ref
  // leaves no tracking error.
  const OcpModel model = defaultModel();
  std::mt19937 rng(41u);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  InputSequence velocities;
  for (int k = 0; k < model.horizon(); ++k) velocities.push_back(Input(uni(rng), uni(rng), uni(rng)));
  InputSequence u;
  iwander_cbmpc::StateTrajectory poses;
  iwander_cbmpc::referenceInputs(velocities, model.step(), u, poses);
  const Rollout r = rolloutOf(model, u);
  for (int k = 0; k <= model.horizon(); ++k) {
    EXPECT_VEC_NEAR(r.states[k], poses[k], 1e-12) << "k " << k;
  }
}

TEST(OcpModel, ReferencePosesOfASteadyModelAreItsRk4Poses) {
  // At the model's steady velocity F / D the rectangle rule is exact: the poses are RK4's.
  iwander_cbmpc::AdmittanceSettings adm;
  const OcpModel model = defaultModel();
  const iwander_cbmpc::Wrench w(10.0, -4.0, 3.0);
  iwander_cbmpc::StateTrajectory rk4;
  InputSequence velocities;
  iwander_cbmpc::admittanceReference(adm, w, w.cwiseQuotient(adm.damping), model.step(),
                                     model.horizon(), rk4, &velocities);
  InputSequence u;
  iwander_cbmpc::StateTrajectory poses;
  iwander_cbmpc::referenceInputs(velocities, model.step(), u, poses);
  for (int k = 0; k <= model.horizon(); ++k) {
    EXPECT_VEC_NEAR(poses[k], rk4[k], 1e-12) << "k " << k;
  }
}

TEST(OcpModel, ReferenceDeviationCostMatchesTheNaiveEvaluation) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(43u);
  for (const auto& [effort, jerk] : kDeviationTerms) {
    for (int trial = 0; trial < 4; ++trial) {
      const OcpData data =
          withReferenceTerms(randomData(rng, model.horizon()), rng, model.step(), effort, jerk);
      const InputSequence u = randomInputs(rng, model.horizon());
      const double expected = naiveCost(model.settings(), data, u, {});
      EXPECT_NEAR(model.cost(data, u, {}, rolloutOf(model, u), nullptr, nullptr), expected,
                  1e-12 * expected)
          << toString(effort) << "/" << toString(jerk) << " trial " << trial;
    }
  }
}

TEST(OcpModel, EffortDeviationVanishesAlongTheReference) {
  // u = u_ref with the plain jerk term: the effort term is zero, the plain jerk is not.
  const OcpModel model = defaultModel();
  std::mt19937 rng(47u);
  const OcpData data =
      withReferenceTerms(randomData(rng, model.horizon()), rng, model.step(),
                         InputPenalty::kReferenceDeviation, InputPenalty::kAbsolute);
  const InputSequence& u = data.reference_inputs;
  OcpSettings effort_only = model.settings();
  effort_only.weight_jerk.setZero();
  effort_only.weight_tracking.setConstant(1e-300);
  const OcpModel only_effort(effort_only, FootprintSettings());
  EXPECT_NEAR(only_effort.cost(data, u, {}, rolloutOf(only_effort, u), nullptr, nullptr), 0.0,
              1e-12);
  OcpSettings jerk_only = effort_only;
  jerk_only.weight_jerk = model.settings().weight_jerk;
  const OcpModel with_jerk(jerk_only, FootprintSettings());
  EXPECT_GT(with_jerk.cost(data, u, {}, rolloutOf(with_jerk, u), nullptr, nullptr), 1e-3);
}

TEST(OcpModel, BothDeviationTermsVanishAlongTheReference) {
  // u = u_ref costs nothing at all, whatever the reference and the applied history do: the
  // past counts as no deviation.
  const OcpModel model = defaultModel();
  std::mt19937 rng(59u);
  OcpData data = withReferenceTerms(randomData(rng, model.horizon()), rng, model.step(),
                                    InputPenalty::kReferenceDeviation,
                                    InputPenalty::kReferenceDeviation);
  const InputSequence& u = data.reference_inputs;
  EXPECT_NEAR(model.cost(data, u, {}, rolloutOf(model, u), nullptr, nullptr), 0.0, 1e-18);
  data.previous_input += Input(0.3, -0.2, 0.5);
  EXPECT_NEAR(model.cost(data, u, {}, rolloutOf(model, u), nullptr, nullptr), 0.0, 1e-18);
}

TEST(OcpModel, JerkDeviationOfATwoStepCaseByHand) {
  // N = 2, T = 0.1, x only. u_ref = (0.1, 0.2) (the model's velocities at the steps' ends);
  // history u_{-1} = u_{-2} = 0.3 (no deviation in the past); plan u = (0.1, 0.1).
  // d = u - u_ref: d_{-2} = d_{-1} = 0, d_0 = 0, d_1 = -0.1.
  // jerk_0 = (0 - 0 + 0) / 0.01 = 0; jerk_1 = (-0.1 - 0 + 0) / 0.01 = -10 -> 0.1 * 100 = 10.
  // Tracking against the reference (0) -> (0.01) -> (0.03): x_1 = 0.01, x_2 = 0.02, so
  // 15 * 1e-4 = 1.5e-3. Effort (absolute): 25 * (0.01 + 0.01) = 0.5.
  const OcpModel model = shortModel(2);
  OcpData data;
  data.reference = {State::Zero(), State(0.01, 0.0, 0.0), State(0.03, 0.0, 0.0)};
  data.previous_input = data.previous_input2 = Input(0.3, 0.0, 0.0);
  data.jerk_term = InputPenalty::kReferenceDeviation;
  iwander_cbmpc::StateTrajectory poses;
  iwander_cbmpc::referenceInputs({Input(0.1, 0.0, 0.0), Input(0.2, 0.0, 0.0)}, 0.1,
                                 data.reference_inputs, poses);
  for (int k = 0; k <= 2; ++k) EXPECT_VEC_NEAR(poses[k], data.reference[k], 1e-15);
  const InputSequence u(2, Input(0.1, 0.0, 0.0));
  EXPECT_NEAR(model.cost(data, u, {}, rolloutOf(model, u), nullptr, nullptr),
              1.5e-3 + 0.5 + 10.0, 1e-9);
  // The plain jerk of the same plan: (0.1 - 0.6 + 0.3) / 0.01 = -20 and (0.1 - 0.2 + 0.3) /
  // 0.01 = 20, so 0.1 * 800 = 80.
  data.jerk_term = InputPenalty::kAbsolute;
  EXPECT_NEAR(model.cost(data, u, {}, rolloutOf(model, u), nullptr, nullptr),
              1.5e-3 + 0.5 + 80.0, 1e-9);
}

TEST(OcpModel, ReferenceDeviationCostGradientMatchesFiniteDifferences) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(53u);
  for (const auto& [effort, jerk] : kDeviationTerms) {
    for (int trial = 0; trial < 3; ++trial) {
      const OcpData data =
          withReferenceTerms(randomData(rng, model.horizon()), rng, model.step(), effort, jerk);
      const InputSequence u = randomInputs(rng, model.horizon());
      InputSequence grad_u;
      model.cost(data, u, {}, rolloutOf(model, u), &grad_u, nullptr);
      const auto j_of_u = [&](const InputSequence& v) {
        return model.cost(data, v, {}, rolloutOf(model, v), nullptr, nullptr);
      };
      const Eigen::VectorXd fd_u = flatten(centralDifferenceGradient(j_of_u, u));
      EXPECT_VEC_NEAR(flatten(grad_u), fd_u, gradientTolerance(fd_u, 1e-6))
          << toString(effort) << "/" << toString(jerk) << " trial " << trial;
    }
  }
}

TEST(OcpModel, CostValueDoesNotDependOnTheGradientRequest) {
  // Asking for gradients must not change the value.
  const OcpModel model = defaultModel();
  std::mt19937 rng(19u);
  const OcpData data = randomData(rng, model.horizon());
  const InputSequence u = randomInputs(rng, model.horizon());
  const std::vector<double> slack(model.horizon(), 0.01);
  const Rollout r = rolloutOf(model, u);
  InputSequence grad_u;
  std::vector<double> grad_s;
  EXPECT_EQ(model.cost(data, u, slack, r, &grad_u, &grad_s),
            model.cost(data, u, slack, r, nullptr, nullptr));
}

TEST(OcpModel, CostGradientMatchesFiniteDifferences) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(29u);
  for (int trial = 0; trial < 5; ++trial) {
    const OcpData data = randomData(rng, model.horizon());
    const InputSequence u = randomInputs(rng, model.horizon());
    std::vector<double> slack(model.horizon());
    std::uniform_real_distribution<double> sd(0.0, 0.1);
    for (double& s : slack) s = sd(rng);

    InputSequence grad_u(3, Input::Constant(kNaN));  // wrong size and content: must be reset
    std::vector<double> grad_s;
    model.cost(data, u, slack, rolloutOf(model, u), &grad_u, &grad_s);
    ASSERT_EQ(grad_u.size(), static_cast<std::size_t>(model.horizon()));
    ASSERT_EQ(grad_s.size(), static_cast<std::size_t>(model.horizon()));

    const auto j_of_u = [&](const InputSequence& v) {
      return model.cost(data, v, slack, rolloutOf(model, v), nullptr, nullptr);
    };
    const Eigen::VectorXd fd_u = flatten(centralDifferenceGradient(j_of_u, u));
    // The jerk weight K / T^4 = 1e3 makes gradients O(1e3); the rounding error of the
    // difference is eps J / h ~ 1e-6 relative to that.
    EXPECT_VEC_NEAR(flatten(grad_u), fd_u, gradientTolerance(fd_u, 1e-6)) << "trial " << trial;

    const auto j_of_s = [&](const Eigen::VectorXd& s) {
      const std::vector<double> sv(s.data(), s.data() + s.size());
      return model.cost(data, u, sv, rolloutOf(model, u), nullptr, nullptr);
    };
    const Eigen::VectorXd fd_s = centralDifferenceGradient(j_of_s, flatten(slack));
    EXPECT_VEC_NEAR(flatten(grad_s), fd_s, gradientTolerance(fd_s, 1e-6)) << "trial " << trial;
  }
}

TEST(OcpModel, CostGradientWithoutSlackMatchesFiniteDifferencesOnAShortHorizon) {
  // N = 2 exercises the history terms at k = 0, 1 with nothing in between.
  const OcpModel model = shortModel(2);
  std::mt19937 rng(31u);
  const OcpData data = randomData(rng, 2);
  const InputSequence u = randomInputs(rng, 2);
  InputSequence grad_u;
  model.cost(data, u, {}, rolloutOf(model, u), &grad_u, nullptr);
  const auto j_of_u = [&](const InputSequence& v) {
    return model.cost(data, v, {}, rolloutOf(model, v), nullptr, nullptr);
  };
  const Eigen::VectorXd fd_u = flatten(centralDifferenceGradient(j_of_u, u));
  EXPECT_VEC_NEAR(flatten(grad_u), fd_u, gradientTolerance(fd_u, 1e-6));
}

// ---- row and rowGradient --------------------------------------------------------------------

TEST(OcpModel, RowIsTheFootprintRowAtTheRolledOutState) {
  const OcpModel model = defaultModel();
  std::mt19937 rng(37u);
  const InputSequence u = randomInputs(rng, model.horizon());
  const Rollout r = rolloutOf(model, u);
  const Point2 p(0.9, -0.6);
  for (int k : {0, 5, model.horizon() - 1}) {
    for (int j = 0; j < kFaceCount; ++j) {
      // Written out: O = R(theta_k)(p - q_k), rate n^T (omega J O - v), gamma = 1.
      const State& x = r.states[k];
      const double c = std::cos(x.z());
      const double s = std::sin(x.z());
      const Eigen::Vector2d o(c * (p.x() - x.x()) + s * (p.y() - x.y()),
                              -s * (p.x() - x.x()) + c * (p.y() - x.y()));
      const Eigen::Vector2d n = iwander_cbmpc::faceNormal(j);
      const double rate =
          n.dot(u[k].z() * Eigen::Vector2d(o.y(), -o.x()) - u[k].head<2>());
      const double h = n.dot(o) - model.cbf().faceOffset(j);
      EXPECT_NEAR(model.row(r, u, k, p, j, -0.05), rate + (h + 0.05), kTol)
          << "k = " << k << " face " << j;
    }
  }
}

TEST(OcpModel, RowGradientMatchesFiniteDifferencesThroughTheRollout) {
  const OcpModel model = defaultModel();
  const int n = model.horizon();
  std::mt19937 rng(43u);
  const Point2 points[] = {Point2(0.9, -0.6), Point2(-0.7, 0.8), Point2(1.4, 0.2),
                           Point2(0.1, -1.1)};
  for (int trial = 0; trial < 3; ++trial) {
    const InputSequence u = randomInputs(rng, n);
    const Rollout r = rolloutOf(model, u);
    for (int k : {0, 1, 7, n - 1}) {
      for (const Point2& p : points) {
        for (int j = 0; j < kFaceCount; ++j) {
          SCOPED_TRACE(::testing::Message() << "trial " << trial << " k = " << k << " face "
                                            << j << " p = " << p.transpose());
          // Entries beyond k must be left as they were.
          InputSequence grad(n, Input::Constant(42.0));
          model.rowGradient(r, u, k, p, j, -0.02, grad);
          const auto row_of_u = [&](const InputSequence& v) {
            return model.row(rolloutOf(model, v), v, k, p, j, -0.02);
          };
          const InputSequence fd = centralDifferenceGradient(row_of_u, u);
          for (int m = 0; m <= k; ++m) {
            EXPECT_VEC_NEAR(grad[m], fd[m], 1e-7) << "m = " << m;
          }
          for (int m = k + 1; m < n; ++m) {
            EXPECT_VEC_NEAR(grad[m], Input::Constant(42.0), 0.0) << "m = " << m;
            // The row at step k cannot depend on later inputs.
            EXPECT_VEC_NEAR(fd[m], Input::Zero(), 1e-9) << "m = " << m;
          }
        }
      }
    }
  }
}

// ---- maxViolation ---------------------------------------------------------------------------

TEST(OcpModel, NoViolationAtRestWithPointsOutside) {
  // u = 0: every row is gamma h_j* > 0 for a point outside, and no bound is touched.
  const OcpModel model = defaultModel();
  OcpData data;
  data.obstacles = {Point2(1.0, 0.0), Point2(0.0, -0.8), Point2(-1.2, 0.5), Point2(0.7, 0.6)};
  const InputSequence u(model.horizon(), Input::Zero());
  EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0);
  const std::vector<double> slack(model.horizon(), 0.0);
  EXPECT_EQ(model.maxViolation(data, u, slack, rolloutOf(model, u)), 0.0);
}

TEST(OcpModel, InputBoundViolationIsTheExcess) {
  // Limits (1, 1, 1.5): 1.3 m/s exceeds by 0.3, -1.9 rad/s by 0.4; the worst counts.
  const OcpModel model = defaultModel();
  const OcpData data;
  InputSequence u(model.horizon(), Input::Zero());
  u[3].x() = 1.3;
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.3, kTol);
  u[5].z() = -1.9;
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.4, kTol);
  // Exactly at the limit is feasible.
  InputSequence at_limit(model.horizon(), Input(1.0, -1.0, 1.5));
  EXPECT_EQ(model.maxViolation(data, at_limit, {}, rolloutOf(model, at_limit)), 0.0);
}

// A point 0.10 m ahead of the front face and 0.5 m/s forward at k = 0 only:
// r_0 = -0.5 + 1 * 0.10 = -0.4. After the step the robot has moved 0.05 m and stops, so the
// later rows are +0.05: the violation is 0.4, at k = 0.
static OcpData pointAhead() {
  OcpData data;
  data.obstacles = {Point2(0.55, 0.0)};
  return data;
}

static InputSequence forwardAtFirstStep(int n, double speed) {
  InputSequence u(n, Input::Zero());
  u[0].x() = speed;
  return u;
}

TEST(OcpModel, DetectsACbfViolation) {
  const OcpModel model = defaultModel();
  const InputSequence u = forwardAtFirstStep(model.horizon(), 0.5);
  EXPECT_NEAR(model.maxViolation(pointAhead(), u, {}, rolloutOf(model, u)), 0.4, kTol);
  // 0.1 m/s is exactly the admissible rate gamma h = 0.1 (to rounding).
  const InputSequence slow = forwardAtFirstStep(model.horizon(), 0.1);
  EXPECT_NEAR(model.maxViolation(pointAhead(), slow, {}, rolloutOf(model, slow)), 0.0, kTol);
}

TEST(OcpModel, SlackRelaxesARow) {
  const OcpModel model = defaultModel();
  const InputSequence u = forwardAtFirstStep(model.horizon(), 0.5);
  const Rollout r = rolloutOf(model, u);
  std::vector<double> slack(model.horizon(), 0.0);
  slack[0] = 0.3;
  EXPECT_NEAR(model.maxViolation(pointAhead(), u, slack, r), 0.1, kTol);
  slack[0] = 0.4;
  EXPECT_NEAR(model.maxViolation(pointAhead(), u, slack, r), 0.0, kTol);
  // The slack of another step does not help step 0.
  slack[0] = 0.0;
  slack[1] = 1.0;
  EXPECT_NEAR(model.maxViolation(pointAhead(), u, slack, r), 0.4, kTol);
}

TEST(OcpModel, NegativeSlackIsAViolation) {
  const OcpModel model = defaultModel();
  const InputSequence u(model.horizon(), Input::Zero());
  std::vector<double> slack(model.horizon(), 0.0);
  slack[4] = -0.2;
  EXPECT_NEAR(model.maxViolation(OcpData{}, u, slack, rolloutOf(model, u)), 0.2, kTol);
}

TEST(OcpModel, ViolationUsesTheActiveFaceAtTheCheckedState) {
  // Beyond the front-left corner, (0.75, 0.5): h_front = 0.30 > h_left = 0.10. Sliding left
  // at 0.35 m/s would break the left-face row (-0.35 + 0.10) but the front face separates
  // (row 0 + 0.30), so the plan is feasible.
  const OcpModel model = defaultModel();
  OcpData data;
  data.obstacles = {Point2(0.75, 0.5)};
  InputSequence u(model.horizon(), Input::Zero());
  u[0].y() = 0.35;
  EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0);
  // Beyond the same corner but nearer the left face's extension, (0.55, 0.9): h_left = 0.5 is
  // active, so driving forward at 0.3 m/s (front row -0.3 + 0.1) is feasible too.
  data.obstacles = {Point2(0.55, 0.9)};
  u[0] = Input(0.3, 0.0, 0.0);
  EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0);
}

TEST(OcpModel, BarrierFloorAllowsEscapeButNotDeeperIntrusion) {
  // A point inside, 0.15 m behind the front face: h_0 = -0.15 = floor.
  const OcpModel model = defaultModel();
  OcpData data;
  data.obstacles = {Point2(0.3, 0.0)};
  data.barrier_floor = {-0.15};
  InputSequence u(model.horizon(), Input::Zero());
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0, kTol);
  u[0].x() = -0.2;  // backing away: rate +0.2
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0, kTol);
  u[0].x() = 0.2;  // deeper at 0.2 m/s: r_0 = -0.2; then r_1 = 0 + (-0.17 + 0.15) = -0.02
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.2, kTol);
  // Without the floor the point at rest already violates by gamma * 0.15.
  data.barrier_floor.clear();
  InputSequence rest(model.horizon(), Input::Zero());
  EXPECT_NEAR(model.maxViolation(data, rest, {}, rolloutOf(model, rest)), 0.15, kTol);
}

TEST(OcpModel, NonFiniteNumbersAreNeverFeasible) {
  const OcpModel model = defaultModel();
  const OcpData data = pointAhead();
  for (int d = 0; d < 3; ++d) {
    InputSequence u(model.horizon(), Input::Zero());
    u[7][d] = kNaN;
    EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), kInf) << "channel " << d;
    // Also when no point is present: the bound check alone must not swallow the NaN.
    EXPECT_EQ(model.maxViolation(OcpData{}, u, {}, rolloutOf(model, u)), kInf)
        << "channel " << d;
  }
  InputSequence u(model.horizon(), Input::Zero());
  u[0].x() = kInf;
  EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), kInf);
  InputSequence zero(model.horizon(), Input::Zero());
  std::vector<double> slack(model.horizon(), 0.0);
  slack[2] = kNaN;
  EXPECT_EQ(model.maxViolation(data, zero, slack, rolloutOf(model, zero)), kInf);
}

TEST(OcpModel, WrongNumberOfInputsIsNeverFeasible) {
  const OcpModel model = defaultModel();
  const InputSequence full(model.horizon(), Input::Zero());
  const Rollout r = rolloutOf(model, full);
  const InputSequence short_plan(model.horizon() - 1, Input::Zero());
  EXPECT_EQ(model.maxViolation(OcpData{}, short_plan, {}, r), kInf);
}

TEST(OcpModel, YawBandBoundsTheYawRateBetweenZeroAndTheReference) {
  // Limits (1, 1, 1.5). Band 0.01: reference -0.3 -> [-0.31, 0.01]; +0.2 -> [-0.01, 0.21];
  // +2 -> [-0.01, 1.5] (the input limit wins); band < 0 -> +-1.5 whatever the reference.
  const OcpModel model = defaultModel();
  OcpData data;
  data.yaw_band = 0.01;
  data.yaw_rate_reference.assign(model.horizon(), 0.0);
  data.yaw_rate_reference[0] = -0.3;
  data.yaw_rate_reference[1] = 0.2;
  data.yaw_rate_reference[2] = 2.0;
  Input lower;
  Input upper;
  model.inputBounds(data, 0, lower, upper);
  EXPECT_VEC_NEAR(lower, Input(-1.0, -1.0, -0.31), kTol);
  EXPECT_VEC_NEAR(upper, Input(1.0, 1.0, 0.01), kTol);
  model.inputBounds(data, 1, lower, upper);
  EXPECT_NEAR(lower.z(), -0.01, kTol);
  EXPECT_NEAR(upper.z(), 0.21, kTol);
  model.inputBounds(data, 2, lower, upper);
  EXPECT_NEAR(upper.z(), 1.5, kTol);
  model.inputBounds(data, 3, lower, upper);  // reference 0: the band alone
  EXPECT_NEAR(lower.z(), -0.01, kTol);
  EXPECT_NEAR(upper.z(), 0.01, kTol);

  // The exact check sees the band: turning left at 0.05 against the reference -0.3 at step 0.
  InputSequence u(model.horizon(), Input::Zero());
  u[0].z() = 0.05;
  EXPECT_NEAR(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.04, kTol);
  data.yaw_band = -1.0;
  EXPECT_EQ(model.maxViolation(data, u, {}, rolloutOf(model, u)), 0.0);
  model.inputBounds(data, 0, lower, upper);
  EXPECT_NEAR(lower.z(), -1.5, kTol);
  EXPECT_NEAR(upper.z(), 1.5, kTol);
}
