// The simulated protocol: the plan has the paper's structure (Sec. IV), subjects are
// drawn within their documented bounds and reproducibly, and running a plan is deterministic
// and independent of the number of threads.
#include <gtest/gtest.h>

#include <cmath>

#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "iwander_cbmpc/sim/protocol.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

bool within(double v, const TruncatedNormal& d) { return v >= d.lower && v <= d.upper; }

TEST(Protocol, PlanHasThePapersStructure) {
  ProtocolSettings settings;  // 12 subjects, both tasks
  const ProtocolPlan plan = makePlan(settings);
  ASSERT_EQ(plan.subjects.size(), 12u);
  EXPECT_EQ(plan.trials.size(), 12u * 2u * 8u);

  std::map<std::tuple<int, ControllerKind, std::string>, int> per_condition;
  std::map<std::tuple<int, ControllerKind, bool>, int> corridor_direction;
  std::map<int, std::set<ControllerKind>> controllers_of;
  std::set<std::string> ids;
  std::set<std::uint32_t> seeds;
  for (const PlannedTrial& t : plan.trials) {
    ++per_condition[{t.subject, t.controller, t.condition}];
    controllers_of[t.subject].insert(t.controller);
    ids.insert(t.id);
    seeds.insert(t.seed);
    EXPECT_EQ(t.settings.seed, t.seed);
    EXPECT_EQ(t.settings.controller, t.controller);
    EXPECT_DOUBLE_EQ(t.settings.cbmpc.solver.max_solve_time_s, 0.05);  // the default budget
    if (t.task == ProtocolTask::kCorridor) {
      EXPECT_EQ(t.world, "u_corridor");
      EXPECT_EQ(t.condition, "corridor");
      EXPECT_EQ(t.settings.behaviour, UserBehaviour::kSighted);
      ++corridor_direction[{t.subject, t.controller, t.reversed}];
    } else {
      EXPECT_EQ(t.settings.behaviour, UserBehaviour::kBlindfolded);
      EXPECT_FALSE(t.reversed);
      EXPECT_EQ(t.world, "ab_" + t.condition);
    }
  }
  EXPECT_EQ(ids.size(), plan.trials.size()) << "trial ids must be unique";
  EXPECT_EQ(seeds.size(), plan.trials.size()) << "every trial has its own seed";
  for (int s = 1; s <= 12; ++s) {
    EXPECT_EQ(controllers_of[s].size(), 2u) << "subject " << s;
    for (ControllerKind c : {ControllerKind::kCbmpc, ControllerKind::kAdmittance}) {
      EXPECT_EQ((per_condition[{s, c, "corridor"}]), 4);
      for (const char* cond : {"none", "front", "45r", "45l"}) {
        EXPECT_EQ((per_condition[{s, c, cond}]), 1) << "subject " << s << " " << cond;
      }
      EXPECT_EQ((corridor_direction[{s, c, false}]), 2);
      EXPECT_EQ((corridor_direction[{s, c, true}]), 2);
    }
  }
}

TEST(Protocol, SessionOrderFollowsTheSubjectsControllerOrder) {
  const ProtocolPlan plan = makePlan(ProtocolSettings());
  int ac_first = 0;
  for (const Subject& subject : plan.subjects) {
    ac_first += subject.admittance_first ? 1 : 0;
    std::vector<const PlannedTrial*> session;
    for (const PlannedTrial& t : plan.trials) {
      if (t.subject == subject.index) session.push_back(&t);
    }
    ASSERT_EQ(session.size(), 16u);
    const ControllerKind first =
        subject.admittance_first ? ControllerKind::kAdmittance : ControllerKind::kCbmpc;
    for (std::size_t k = 0; k < session.size(); ++k) {
      const PlannedTrial& t = *session[k];
      EXPECT_EQ(t.position, static_cast<int>(k) + 1);
      // corridor block 1, corridor block 2, obstacle block 1, obstacle block 2; 4 trials each
      EXPECT_EQ(t.task, k < 8 ? ProtocolTask::kCorridor : ProtocolTask::kObstacle);
      const bool first_block = (k % 8) < 4;
      EXPECT_EQ(t.block, first_block ? 1 : 2);
      EXPECT_EQ(t.controller == first, first_block);
    }
  }
  EXPECT_EQ(ac_first, 6) << "controller order is counterbalanced";
}

TEST(Protocol, OrdersAreRandomisedButReproducible) {
  ProtocolSettings settings;
  const ProtocolPlan a = makePlan(settings);
  const ProtocolPlan b = makePlan(settings);
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].id, b.trials[i].id);
    EXPECT_EQ(a.trials[i].seed, b.trials[i].seed);
  }
  // Randomised: the controller orders differ between subjects, and the obstacle conditions do
  // not come in the same order in every block.
  std::set<bool> orders;
  for (const Subject& s : a.subjects) orders.insert(s.admittance_first);
  EXPECT_EQ(orders.size(), 2u);
  std::set<std::string> sequences;
  for (int s = 1; s <= 12; ++s) {
    for (ControllerKind c : {ControllerKind::kCbmpc, ControllerKind::kAdmittance}) {
      std::string seq;
      for (const PlannedTrial& t : a.trials) {
        if (t.subject == s && t.controller == c && t.task == ProtocolTask::kObstacle) {
          seq += t.condition + ",";
        }
      }
      sequences.insert(seq);
    }
  }
  EXPECT_GT(sequences.size(), 5u);
  // Another seed gives other orders and seeds.
  settings.seed = 2;
  const ProtocolPlan c = makePlan(settings);
  int same_order = 0;
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    same_order += a.trials[i].id == c.trials[i].id ? 1 : 0;
    EXPECT_NE(a.trials[i].seed, c.trials[i].seed);
  }
  EXPECT_LT(same_order, static_cast<int>(a.trials.size()));
}

TEST(Protocol, TrialSeedDependsOnIdentityNotPosition) {
  const std::uint32_t s = trialSeed(7, 3, ControllerKind::kCbmpc, "corridor", true, 2);
  EXPECT_EQ(s, trialSeed(7, 3, ControllerKind::kCbmpc, "corridor", true, 2));
  EXPECT_NE(s, trialSeed(8, 3, ControllerKind::kCbmpc, "corridor", true, 2));
  EXPECT_NE(s, trialSeed(7, 4, ControllerKind::kCbmpc, "corridor", true, 2));
  EXPECT_NE(s, trialSeed(7, 3, ControllerKind::kAdmittance, "corridor", true, 2));
  EXPECT_NE(s, trialSeed(7, 3, ControllerKind::kCbmpc, "front", true, 2));
  EXPECT_NE(s, trialSeed(7, 3, ControllerKind::kCbmpc, "corridor", false, 2));
  EXPECT_NE(s, trialSeed(7, 3, ControllerKind::kCbmpc, "corridor", true, 1));
  // The same trial gets the same seed whatever the subject's controller order.
  const ProtocolPlan plan = makePlan(ProtocolSettings());
  for (const PlannedTrial& t : plan.trials) {
    EXPECT_EQ(t.seed, trialSeed(1, t.subject, t.controller, t.condition, t.reversed,
                                t.repetition));
  }
}

TEST(Protocol, SubjectsWithinTheirBoundsAndReproducible) {
  const SubjectDistribution d;
  ASSERT_TRUE(d.validate().empty()) << describe(d.validate());
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const std::vector<Subject> subjects = drawSubjects(d, 12, seed);
    const std::vector<Subject> again = drawSubjects(d, 12, seed);
    ASSERT_EQ(subjects.size(), 12u);
    for (std::size_t i = 0; i < subjects.size(); ++i) {
      const SimulatedUserSettings& u = subjects[i].user;
      EXPECT_EQ(subjects[i].index, static_cast<int>(i) + 1);
      EXPECT_TRUE(within(u.mass, d.mass)) << u.mass;
      EXPECT_TRUE(within(u.preferred_speed, d.preferred_speed)) << u.preferred_speed;
      EXPECT_TRUE(within(u.velocity_gain, d.velocity_gain)) << u.velocity_gain;
      EXPECT_TRUE(within(u.heading_gain, d.heading_gain)) << u.heading_gain;
      EXPECT_TRUE(within(u.reaction_delay_s, d.reaction_delay_s)) << u.reaction_delay_s;
      EXPECT_TRUE(within(u.force_noise_std, d.force_noise_std)) << u.force_noise_std;
      EXPECT_TRUE(u.validate().empty()) << describe(u.validate());
      EXPECT_EQ(u.mass, again[i].user.mass);
      EXPECT_EQ(u.preferred_speed, again[i].user.preferred_speed);
      EXPECT_EQ(u.velocity_gain, again[i].user.velocity_gain);
      EXPECT_EQ(u.heading_gain, again[i].user.heading_gain);
      EXPECT_EQ(u.reaction_delay_s, again[i].user.reaction_delay_s);
      EXPECT_EQ(u.force_noise_std, again[i].user.force_noise_std);
      EXPECT_EQ(subjects[i].admittance_first, again[i].admittance_first);
      // Untouched fields keep their defaults.
      EXPECT_EQ(u.damping_compensation, SimulatedUserSettings().damping_compensation);
      EXPECT_EQ(u.max_force, SimulatedUserSettings().max_force);
    }
  }
  // Subjects differ from one another, and subject i does not depend on the count.
  const std::vector<Subject> twelve = drawSubjects(d, 12, 1);
  const std::vector<Subject> three = drawSubjects(d, 3, 1);
  EXPECT_NE(twelve[0].user.mass, twelve[1].user.mass);
  for (std::size_t i = 0; i < three.size(); ++i) {
    EXPECT_EQ(three[i].user.mass, twelve[i].user.mass);
    EXPECT_EQ(three[i].user.preferred_speed, twelve[i].user.preferred_speed);
  }
  // The sample looks like its distribution: mean mass of 600 subjects near 71.67 kg.
  double sum = 0.0;
  const std::vector<Subject> many = drawSubjects(d, 600, 3);
  for (const Subject& s : many) sum += s.user.mass;
  EXPECT_NEAR(sum / 600.0, 71.67, 1.5);
}

TEST(Protocol, TrialsVaryWithinASubjectWithinTheDocumentedRanges) {
  const SubjectDistribution d;
  const Subject subject = drawSubjects(d, 1, 5)[0];
  const SimulatedUserSettings& base = subject.user;
  double sum_speed = 0.0, sum_speed2 = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t seed = 1000u + static_cast<std::uint32_t>(i);
    const SimulatedUserSettings u = trialUser(d, base, seed);
    const SimulatedUserSettings again = trialUser(d, base, seed);
    EXPECT_EQ(u.preferred_speed, again.preferred_speed);
    EXPECT_EQ(u.gait_phase_rad, again.gait_phase_rad);
    EXPECT_EQ(u.seed, seed);
    const double f_speed = u.preferred_speed / base.preferred_speed;
    EXPECT_GE(f_speed, 1.0 - 2.0 * d.preferred_speed_cv - 1e-12);
    EXPECT_LE(f_speed, 1.0 + 2.0 * d.preferred_speed_cv + 1e-12);
    // One gain factor for both corrections.
    EXPECT_NEAR(u.velocity_gain / base.velocity_gain, u.heading_gain / base.heading_gain, 1e-12);
    EXPECT_LE(std::abs(u.velocity_gain / base.velocity_gain - 1.0), 2.0 * d.gain_cv + 1e-12);
    EXPECT_LE(std::abs(u.reaction_delay_s / base.reaction_delay_s - 1.0),
              2.0 * d.reaction_delay_cv + 1e-12);
    EXPECT_TRUE(within(u.gait_force_amplitude, d.gait_force_amplitude));
    EXPECT_TRUE(within(u.gait_frequency_hz, d.gait_frequency_hz));
    EXPECT_GE(u.gait_phase_rad, 0.0);
    EXPECT_LT(u.gait_phase_rad, 2.0 * M_PI);
    EXPECT_TRUE(u.validate().empty()) << describe(u.validate());
    EXPECT_EQ(u.mass, base.mass);  // the body does not change between trials
    sum_speed += f_speed;
    sum_speed2 += f_speed * f_speed;
  }
  // The spread is the documented one (a +- 2 sd truncated normal has sd 0.88 cv).
  const double mean = sum_speed / n;
  const double sd = std::sqrt(sum_speed2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(sd, 0.88 * d.preferred_speed_cv, 0.2 * d.preferred_speed_cv);
  // The plan gives each trial of a subject its own user.
  ProtocolSettings settings;
  settings.subjects = 1;
  const ProtocolPlan plan = makePlan(settings);
  ASSERT_GE(plan.trials.size(), 2u);
  EXPECT_NE(plan.trials[0].settings.user.preferred_speed,
            plan.trials[1].settings.user.preferred_speed);
  // No variation asked for: the subject as drawn.
  SubjectDistribution none = d;
  none.preferred_speed_cv = none.gain_cv = none.reaction_delay_cv = 0.0;
  EXPECT_EQ(trialUser(none, base, 7u).preferred_speed, base.preferred_speed);
  none.gain_cv = 0.5;
  EXPECT_FALSE(none.validate().empty());
}

TEST(Protocol, InvalidDistributionAndSettingsThrow) {
  SubjectDistribution d;
  d.mass.lower = 200.0;  // above the upper bound
  EXPECT_FALSE(d.validate().empty());
  EXPECT_THROW(drawSubjects(d, 12, 1), std::invalid_argument);
  d = SubjectDistribution();
  d.preferred_speed.lower = 0.0;  // would allow a zero preferred speed
  EXPECT_FALSE(d.validate().empty());
  EXPECT_THROW(drawSubjects(SubjectDistribution(), 0, 1), std::invalid_argument);
  ProtocolSettings s;
  s.tasks.clear();
  EXPECT_THROW(makePlan(s), std::invalid_argument);
}

// A tiny plan: the no-obstacle A-to-B trial of subject 1 with both controllers, shortened.
std::vector<PlannedTrial> tinyPlan(std::uint64_t seed) {
  ProtocolSettings settings;
  settings.seed = seed;
  settings.subjects = 1;
  settings.tasks = {ProtocolTask::kObstacle};
  settings.obstacle_timeout_s = 6.0;
  // Timing belongs to the benchmarks: a generous budget keeps the clock out of the results.
  settings.base.cbmpc.solver.max_solve_time_s = 2.0;
  std::vector<PlannedTrial> tiny;
  for (const PlannedTrial& t : makePlan(settings).trials) {
    if (t.condition == "none") tiny.push_back(t);
  }
  return tiny;
}

void expectSameDeterministicColumns(const std::vector<TrialSummary>& a,
                                    const std::vector<TrialSummary>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(summaryCsvRow(a[i]), summaryCsvRow(b[i]));
    EXPECT_EQ(a[i].metrics.linear_energy, b[i].metrics.linear_energy);
    EXPECT_EQ(a[i].metrics.mean_jerk, b[i].metrics.mean_jerk);
    EXPECT_EQ(a[i].path_length_m, b[i].path_length_m);
  }
}

TEST(Protocol, RunningIsDeterministicAndIndependentOfThreads) {
  const WorldLibrary worlds = loadProtocolWorlds(IWANDER_WORLDS_DIR);
  const std::vector<PlannedTrial> plan = tinyPlan(5);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_NE(plan[0].controller, plan[1].controller);

  std::vector<std::size_t> progress;
  std::size_t results = 0;
  const auto one = runTrials(plan, worlds, 1, [&results](const PlannedTrial&, const TrialResult&) {
    ++results;  // one job: no data race
  }, [&progress](std::size_t done, std::size_t total, const TrialSummary&) {
    EXPECT_EQ(total, 2u);
    progress.push_back(done);
  });
  EXPECT_EQ(results, 2u);
  EXPECT_EQ(progress, (std::vector<std::size_t>{1, 2}));
  const auto two = runTrials(plan, worlds, 2);
  const auto again = runTrials(plan, worlds, 2);
  expectSameDeterministicColumns(one, two);
  expectSameDeterministicColumns(two, again);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    EXPECT_EQ(one[i].id, plan[i].id) << "results come in plan order";
    EXPECT_TRUE(one[i].error.empty()) << one[i].error;
    EXPECT_EQ(one[i].collisions, 0);
    EXPECT_GT(one[i].path_length_m, 1.0);
    EXPECT_GT(one[i].metrics.linear_energy, 0.0);
    EXPECT_NEAR(one[i].time_s, 6.0, 1e-9);  // the shortened timeout
    EXPECT_EQ(one[i].budget_steps, 0);
  }
  // A different protocol seed gives different noise, hence different numbers.
  const auto other = runTrials(tinyPlan(6), worlds, 2);
  EXPECT_NE(summaryCsvRow(other[0]), summaryCsvRow(one[0]));
}

TEST(Protocol, MissingWorldIsReportedNotThrown) {
  std::vector<PlannedTrial> plan = tinyPlan(1);
  plan[0].world = "no_such_world";
  const auto out = runTrials(plan, loadProtocolWorlds(IWANDER_WORLDS_DIR), 2);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NE(out[0].error.find("no_such_world"), std::string::npos);
  EXPECT_TRUE(out[1].error.empty());
  EXPECT_NE(summaryCsvRow(out[0]).find("\"world 'no_such_world' is not loaded\""),
            std::string::npos);
}

TEST(Protocol, CsvRowsMatchTheirHeaders) {
  const auto count = [](const std::string& s) {
    std::size_t n = 1;
    bool quoted = false;
    for (char c : s) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) ++n;
    }
    return n;
  };
  TrialSummary s;
  s.id = "x";
  s.error = "a, \"quoted\" message";
  EXPECT_EQ(count(summaryCsvRow(s)), count(summaryCsvHeader()));
  EXPECT_EQ(count(timingCsvRow(s)), count(timingCsvHeader()));
  Subject subject;
  EXPECT_EQ(count(subjectCsvRow(subject)), count(subjectCsvHeader()));
  // Timing never enters the deterministic row.
  TrialSummary slow = s;
  slow.solve_p99_ms = 42.0;
  slow.wall_s = 3.0;
  slow.budget_steps = 4;
  EXPECT_EQ(summaryCsvRow(slow), summaryCsvRow(s));
}

}  // namespace
