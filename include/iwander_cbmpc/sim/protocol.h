// The paper's two experiments (Sec. IV) as a seeded, ROS-free simulation protocol:
// simulated subjects, the trial plan, a multi-threaded runner and one summary row per trial.
//
// Subjects. SubjectDistribution draws the SimulatedUserSettings of each simulated subject from
// truncated normal distributions (the constants below, each with why its range is plausible).
// The paper reports twelve healthy adults and only their age, mass and height; apart from the
// mass, whose distribution is the paper's cohort statistic (71.67 +- 11.02 kg), NO parameter of
// the simulated subjects is from the paper. Draws use std::mt19937_64 (fully specified by the
// standard) with our own uniform and Box-Muller transforms, not <random>'s distributions (whose
// algorithms are implementation-defined): the same seed gives the same subjects everywhere.
//
// Plan (paper Sec. IV-A, IV-B), per subject and per controller (CB-MPC, AC):
//   structured navigation: U corridor, sighted user, 4 trials, 2 forward (A -> B) and 2 reversed
//                          (B -> A, sim::reversed), in a seeded random order;
//   unforeseen obstacle:   A to B, blindfolded user, 4 trials, one each of no obstacle, Front,
//                          45 deg R and 45 deg L, in a seeded random order ("the order of the
//                          trials was randomized").
// The order of the two controllers is randomised across subjects and counterbalanced (a seeded
// shuffle of half AC-first, half CB-MPC-first; "the order of the control conditions was
// randomized across participants"). A subject does the corridor task with both controllers in
// their order, then the obstacle task in the same controller order. The simulated user does not
// learn or tire, so the order changes nothing but the position numbers: every trial's seed
// (LiDAR and user noise) is derived from (protocol seed, subject, controller, condition,
// direction, repetition) only, never from the position.
//
// Determinism: runTrials returns the summaries in plan order whatever the number of threads.
// Everything in a TrialSummary except the timing fields (solve_p50_ms, solve_p99_ms,
// solve_max_ms, budget_steps, wall_s) is a function of the plan alone PROVIDED that no CB-MPC
// solve ran into the wall-clock budget solver.max_solve_time_s: a solve cut short by the clock
// returns a different plan on a busier machine. budget_steps counts the control steps that may
// have been cut (solve time >= 95 % of the budget); with budget_steps == 0 in every trial two
// runs of the same plan agree exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "iwander_cbmpc/sim/simulated_user.h"
#include "iwander_cbmpc/sim/walker_simulation.h"
#include "iwander_cbmpc/sim/world.h"

namespace iwander_cbmpc {
namespace sim {

/// A normal distribution N(mean, std^2) truncated to [lower, upper] (by rejection).
struct TruncatedNormal {
  double mean = 0.0;
  double std = 0.0;
  double lower = 0.0;
  double upper = 0.0;
};

/// The distributions of the simulated subjects' parameters. Each member's comment says why the
/// range is plausible for a healthy adult walking in a trunk-supported omnidirectional walker.
/// Everything not listed keeps the SimulatedUserSettings default (damping_compensation = 20
/// N s/m: the user has adapted to the walker's damping D; max_force, max_torque, tolerances
/// and the blindfolded probing behaviour are the same for everyone).
struct SubjectDistribution {
  /// Body mass [kg]. The paper's cohort: 71.67 +- 11.02 kg (the one statistic taken from the
  /// paper); truncated at +- 2 std (49.6 .. 93.7 kg), the range of healthy adults of that
  /// cohort. It only bounds how fast the user's intention changes (max_force / mass).
  TruncatedNormal mass{71.67, 11.02, 49.63, 93.71};
  /// Preferred walking speed [m/s]. Healthy adults walk freely at 1.2 .. 1.4 m/s; pushing a
  /// walker and rigidly coupled to a trunk support they choose a slower, deliberate pace.
  /// 0.8 +- 0.1 (0.6 .. 1.0 m/s) keeps every subject under the walker's 1 m/s drive limit.
  TruncatedNormal preferred_speed{0.8, 0.1, 0.6, 1.0};
  /// Stiffness of the user's velocity correction K_v [N s/m]: how hard they push per m/s of
  /// speed error. 40 +- 8 (24 .. 56): a 0.5 m/s error then asks 12 .. 28 N, within the
  /// 60 N a person comfortably exerts through a trunk support.
  TruncatedNormal velocity_gain{40.0, 8.0, 24.0, 56.0};
  /// Torque per heading error K_theta [N m/rad]. 10 +- 2 (6 .. 14): with the rotational
  /// admittance (20 kg m^2, 20 N m s/rad) the heading settles with damping ratio 0.92 .. 0.60,
  /// i.e. from overdamped to mildly oscillatory turns, as people turn a walker.
  TruncatedNormal heading_gain{10.0, 2.0, 6.0, 14.0};
  /// Time constant of the user's force response [s]. 0.3 +- 0.06 (0.18 .. 0.42): simple
  /// reaction times to haptic cues are 0.15 .. 0.25 s and voluntary arm force rises over a
  /// further 0.1 .. 0.2 s.
  TruncatedNormal reaction_delay_s{0.3, 0.06, 0.18, 0.42};
  /// White force noise per axis [N]. 1.0 +- 0.3 (0.4 .. 1.6): the sensor sees the gait's
  /// force ripple of a few newtons; this per-sample (40 Hz) noise stands in for its
  /// unpredictable part and differs between a steady and an unsteady walker.
  TruncatedNormal force_noise_std{1.0, 0.3, 0.4, 1.6};

  // Trial-to-trial variation within one subject: every trial multiplies the subject's value by
  // its own factor 1 + cv z, z a standard normal truncated to +- 2 (drawn from the trial's
  // seed, so a trial is reproducible on its own). Without it a subject is the same machine in
  // every trial and every test of the protocol is "significant" whatever the effect size.
  /// Self-selected gait speed varies by 3 .. 6 % between repeated trials of one healthy adult
  /// (more in older and impaired walkers); 5 %.
  double preferred_speed_cv = 0.05;
  /// How firmly a person corrects speed and heading (K_v, K_theta) varies with attention and
  /// fatigue; 10 % (one factor for both: a firmer trial is firmer in both).
  double gain_cv = 0.10;
  /// Simple reaction times vary by 10 .. 20 % from trial to trial; 15 %.
  double reaction_delay_cv = 0.15;
  /// The push profile: the gait's force ripple (SimulatedUser step 6), drawn per trial. A
  /// trunk support sees the stride's force oscillation of a few newtons: 2 +- 0.75 N
  /// (0.5 .. 3.5 N) ...
  TruncatedNormal gait_force_amplitude{2.0, 0.75, 0.5, 3.5};
  /// ... at the step frequency of a slow walk, 1.6 +- 0.15 Hz (1.3 .. 1.9), in a random phase.
  TruncatedNormal gait_frequency_hz{1.6, 0.15, 1.3, 1.9};

  /// Every entry with std < 0, lower > upper, non-finite numbers, or bounds that would make an
  /// invalid SimulatedUserSettings (keys "subjects.<field>"); empty when usable.
  std::vector<SettingsViolation> validate() const;
};

/// One simulated subject.
struct Subject {
  int index = 0;                  ///< 1-based, as in "subject 1 .. 12"
  SimulatedUserSettings user;     ///< the drawn parameters on top of `base`
  /// Controller order: true when the AC block comes first.
  bool admittance_first = false;
};

/// The user of one trial: `subject` with the trial-to-trial variation of `distribution` drawn
/// from `trial_seed` (the noise generator's seed becomes `trial_seed` too).
SimulatedUserSettings trialUser(const SubjectDistribution& distribution,
                                const SimulatedUserSettings& subject, std::uint32_t trial_seed);

/// `count` subjects drawn from `distribution` on top of `base` (whose other fields, e.g. noise
/// of the torque, are kept), reproducible from `seed`; subject i's parameters do not depend on
/// `count`. Throws std::invalid_argument on an invalid distribution or count < 1.
std::vector<Subject> drawSubjects(const SubjectDistribution& distribution, int count,
                                  std::uint64_t seed, const SimulatedUserSettings& base = {});

enum class ProtocolTask { kCorridor, kObstacle };
const char* toString(ProtocolTask task);
/// "corridor" or "obstacle"; false otherwise.
bool parseProtocolTask(const std::string& text, ProtocolTask& task);

/// One trial of the plan.
struct PlannedTrial {
  std::string id;             ///< e.g. "s03_cbmpc_corridor_reverse_r2", unique in a plan
  int subject = 0;            ///< Subject::index
  ControllerKind controller = ControllerKind::kCbmpc;
  ProtocolTask task = ProtocolTask::kCorridor;
  /// "corridor" for the structured navigation; "none", "front", "45r", "45l" for the
  /// obstacle task.
  std::string condition;
  std::string world;          ///< world file name without .yaml
  bool reversed = false;      ///< walked from B back to A
  int repetition = 1;         ///< 1, 2 per direction in the corridor; 1 in the obstacle task
  int block = 1;              ///< 1 when this controller came first for the subject, else 2
  int position = 1;           ///< 1-based position in the subject's session
  std::uint32_t seed = 0;     ///< TrialSettings::seed
  TrialSettings settings;     ///< everything runTrial needs except the world
};

struct ProtocolSettings {
  std::uint64_t seed = 1;
  int subjects = 12;
  std::vector<ProtocolTask> tasks{ProtocolTask::kCorridor, ProtocolTask::kObstacle};
  SubjectDistribution distribution;
  /// Shared by every trial; per trial the user, controller, behaviour, seed and timeout are
  /// replaced. Its cbmpc.solver.max_solve_time_s is the default 0.05 s.
  TrialSettings base;
  /// Simulated time after which a trial gives up [s]. The corridor is about 12 m; a slow AC
  /// run in it takes well over 100 s.
  double corridor_timeout_s = 300.0;
  double obstacle_timeout_s = 120.0;
};

/// Worlds by file name (without .yaml).
using WorldLibrary = std::map<std::string, WorldFile>;

/// The names of the worlds the protocol uses: u_corridor, ab_none, ab_front, ab_45r, ab_45l.
std::vector<std::string> protocolWorldNames();
/// Loads protocolWorldNames() from `directory`; throws WorldFileError.
WorldLibrary loadProtocolWorlds(const std::string& directory);

/// The subjects and the trial plan; throws std::invalid_argument on invalid settings.
struct ProtocolPlan {
  std::vector<Subject> subjects;
  std::vector<PlannedTrial> trials;  ///< subject by subject, each in session order
};
ProtocolPlan makePlan(const ProtocolSettings& settings);

/// The seed of one trial: a hash of its identity (not of its position in the session).
std::uint32_t trialSeed(std::uint64_t protocol_seed, int subject, ControllerKind controller,
                        const std::string& condition, bool reversed, int repetition);

/// Rough wall-clock cost of a trial relative to the others (for scheduling and the ETA).
double expectedCost(const PlannedTrial& trial);

/// The summary row of one trial. All fields but the timing ones are deterministic (see top).
struct TrialSummary {
  std::string id;
  int subject = 0;
  ControllerKind controller = ControllerKind::kCbmpc;
  ProtocolTask task = ProtocolTask::kCorridor;
  std::string condition;
  std::string world;
  bool reversed = false;
  int repetition = 1;
  int block = 1;
  int position = 1;
  std::uint32_t seed = 0;
  TrialMetrics metrics;            ///< E_L, E_A, J_mean, W+, W-, path length, rotation
  int collisions = 0;
  bool reached_goal = false;
  double time_s = 0.0;             ///< simulated duration [s]
  double path_length_m = 0.0;      ///< base path length over every 40 Hz step [m]
  double min_clearance_m = 0.0;    ///< +inf in an empty world
  double max_slack = 0.0;
  int fallbacks = 0;
  int deadline_misses = 0;         ///< TrialResult::deadline_misses
  int shifted_plan_periods = 0;    ///< TrialResult::shifted_plan_periods
  int brakes_below_floor = 0;      ///< TrialResult::brakes_below_floor
  int stopping_guard_periods = 0;  ///< TrialResult::stopping_guard_periods
  double final_distance_m = 0.0;   ///< walker centre to the goal at the end [m]
  std::string error;               ///< runTrial threw: its message (the rest is then empty)
  // Timing (wall clock, machine dependent):
  double solve_p50_ms = 0.0;
  double solve_p99_ms = 0.0;
  double solve_max_ms = 0.0;
  int budget_steps = 0;            ///< CB-MPC steps at >= 95 % of max_solve_time_s
  double wall_s = 0.0;             ///< wall time of runTrial [s]
  /// TrialResult::last_fallback: reason and message of the last braking fallback (the reason
  /// is often the clock, hence with the timing fields).
  std::string last_fallback;
};

TrialSummary summarize(const PlannedTrial& trial, const TrialResult& result, double wall_s);

/// Called on the worker thread as soon as a trial has run, concurrently with other trials (it
/// must be thread-safe; e.g. write the trial's own file). Not called when runTrial threw.
using TrialResultCallback =
    std::function<void(const PlannedTrial& trial, const TrialResult& result)>;
/// Called after each trial, one call at a time (serialised), with the number of trials done.
using ProgressCallback =
    std::function<void(std::size_t done, std::size_t total, const TrialSummary& summary)>;

/// Runs `trials` on `jobs` worker threads (jobs < 1: one; more jobs than trials: one per
/// trial), longest expected first; returns the summaries in the order of `trials`. A trial
/// whose world is not in `worlds` or whose runTrial throws gets a summary with `error` set (so
/// does one whose on_result throws; its metrics are kept). on_progress must not throw.
std::vector<TrialSummary> runTrials(const std::vector<PlannedTrial>& trials,
                                    const WorldLibrary& worlds, int jobs,
                                    const TrialResultCallback& on_result = {},
                                    const ProgressCallback& on_progress = {});

/// The deterministic summary columns as one CSV header / row (trials.csv).
std::string summaryCsvHeader();
std::string summaryCsvRow(const TrialSummary& summary);
/// The timing columns (timing.csv): id, solve_p50_ms, solve_p99_ms, solve_max_ms, budget_steps,
/// wall_s, last_fallback (quoted).
std::string timingCsvHeader();
std::string timingCsvRow(const TrialSummary& summary);
/// subjects.csv: index, controller order and the drawn parameters.
std::string subjectCsvHeader();
std::string subjectCsvRow(const Subject& subject);

}  // namespace sim
}  // namespace iwander_cbmpc
