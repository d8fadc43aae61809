#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/sim/protocol.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// A CB-MPC step at this fraction of the budget may have been cut short by the clock.
constexpr double kBudgetFraction = 0.95;

// ---- seeding: splitmix64 finaliser and FNV-1a, fixed algorithms ------------------------------
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t combine(std::uint64_t h, std::uint64_t v) { return mix64(h ^ mix64(v)); }

std::uint64_t hashText(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// Domain tags, so that the subject, order and trial streams never share a seed.
constexpr std::uint64_t kSubjectTag = 0x5355424a45435453ULL;  // "SUBJECTS"
constexpr std::uint64_t kOrderTag = 0x4f52444552494e47ULL;    // "ORDERING"
constexpr std::uint64_t kTrialTag = 0x545249414c534545ULL;    // "TRIALSEE"
constexpr std::uint64_t kVariationTag = 0x5641524941544e53ULL;  // "VARIATNS"

// ---- draws with fixed algorithms on top of std::mt19937_64 (itself fully specified) ----------
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n) (n >= 1), by rejection: no modulo bias.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    std::uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return x % n;
  }
  /// Standard normal, Box-Muller (one of the pair; the other is dropped for simplicity).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  double truncated(const TruncatedNormal& d) {
    if (d.std == 0.0) return std::clamp(d.mean, d.lower, d.upper);
    // Rejection ends quickly for the ranges we use (+- 2 std keeps 95 % of the draws); after
    // 1000 misses in a row (a range far out in a tail) the mean, clamped, is returned.
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const double v = d.mean + d.std * normal();
      if (v >= d.lower && v <= d.upper) return v;
    }
    return std::clamp(d.mean, d.lower, d.upper);
  }
  template <typename T>
  void shuffle(std::vector<T>& v) {  // Fisher-Yates
    for (std::size_t i = v.size(); i > 1; --i) {
      std::swap(v[i - 1], v[static_cast<std::size_t>(below(i))]);
    }
  }

 private:
  std::mt19937_64 engine_;
};

void checkDistribution(std::vector<SettingsViolation>& out, const char* field,
                       const TruncatedNormal& d, double lowest, bool lowest_inclusive) {
  std::ostringstream os;
  if (!(std::isfinite(d.mean) && std::isfinite(d.std) && std::isfinite(d.lower) &&
        std::isfinite(d.upper))) {
    os << "must be finite";
  } else if (!(d.std >= 0.0)) {
    os << "std is " << d.std << ", must be >= 0";
  } else if (!(d.lower <= d.upper)) {
    os << "lower " << d.lower << " > upper " << d.upper;
  } else if (lowest_inclusive ? !(d.lower >= lowest) : !(d.lower > lowest)) {
    os << "lower is " << d.lower << ", must be " << (lowest_inclusive ? ">= " : "> ") << lowest;
  } else if (!(d.mean >= d.lower && d.mean <= d.upper)) {
    os << "mean " << d.mean << " outside [" << d.lower << ", " << d.upper << "]";
  } else {
    return;
  }
  out.push_back({std::string("subjects.") + field, os.str()});
}

std::string format(const char* fmt, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, v);
  return buffer;
}

// Shortest round-trip text of a double ("%.17g" is exact but noisy; 10 significant digits are
// plenty for the metrics and still deterministic). Infinities print as inf / -inf.
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  return format("%.10g", v);
}

// A CSV field: empty stays empty, anything else is quoted with embedded quotes doubled
// (RFC 4180) and line breaks replaced by spaces.
std::string quoted(const std::string& text) {
  if (text.empty()) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + '"';
}

const char* conditionOfWorld(const std::string& world) {
  if (world == "ab_none") return "none";
  if (world == "ab_front") return "front";
  if (world == "ab_45r") return "45r";
  if (world == "ab_45l") return "45l";
  return "corridor";
}

}  // namespace

std::vector<SettingsViolation> SubjectDistribution::validate() const {
  std::vector<SettingsViolation> out;
  checkDistribution(out, "mass", mass, 0.0, false);
  checkDistribution(out, "preferred_speed", preferred_speed, 0.0, false);
  checkDistribution(out, "velocity_gain", velocity_gain, 0.0, false);
  checkDistribution(out, "heading_gain", heading_gain, 0.0, true);
  checkDistribution(out, "reaction_delay_s", reaction_delay_s, 0.0, true);
  checkDistribution(out, "force_noise_std", force_noise_std, 0.0, true);
  checkDistribution(out, "gait_force_amplitude", gait_force_amplitude, 0.0, true);
  checkDistribution(out, "gait_frequency_hz", gait_frequency_hz, 0.0, false);
  // A factor 1 + cv z with |z| <= 2 stays positive for cv < 0.5.
  for (const auto& [field, cv] : {std::pair<const char*, double>{"preferred_speed_cv",
                                                                 preferred_speed_cv},
                                  {"gain_cv", gain_cv},
                                  {"reaction_delay_cv", reaction_delay_cv}}) {
    if (!(cv >= 0.0 && cv < 0.5)) {
      std::ostringstream os;
      os << "is " << cv << ", must be in [0, 0.5)";
      out.push_back({std::string("subjects.") + field, os.str()});
    }
  }
  return out;
}

SimulatedUserSettings trialUser(const SubjectDistribution& distribution,
                                const SimulatedUserSettings& subject, std::uint32_t trial_seed) {
  Draw draw(combine(kVariationTag, trial_seed));
  const auto factor = [&draw](double cv) {
    return draw.truncated({1.0, cv, 1.0 - 2.0 * cv, 1.0 + 2.0 * cv});
  };
  SimulatedUserSettings user = subject;
  // Fixed draw order: changing it changes every trial.
  user.preferred_speed *= factor(distribution.preferred_speed_cv);
  const double gain = factor(distribution.gain_cv);
  user.velocity_gain *= gain;
  user.heading_gain *= gain;
  user.reaction_delay_s *= factor(distribution.reaction_delay_cv);
  user.gait_force_amplitude = draw.truncated(distribution.gait_force_amplitude);
  user.gait_frequency_hz = draw.truncated(distribution.gait_frequency_hz);
  user.gait_phase_rad = 2.0 * kPi * draw.uniform();
  user.seed = trial_seed;
  return user;
}

std::vector<Subject> drawSubjects(const SubjectDistribution& distribution, int count,
                                  std::uint64_t seed, const SimulatedUserSettings& base) {
  const auto violations = distribution.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid subject distribution: " + describe(violations));
  }
  if (count < 1) throw std::invalid_argument("drawSubjects: count must be >= 1");
  std::vector<Subject> subjects;
  subjects.reserve(static_cast<std::size_t>(count));
  for (int i = 1; i <= count; ++i) {
    Draw draw(combine(combine(seed, kSubjectTag), static_cast<std::uint64_t>(i)));
    Subject s;
    s.index = i;
    s.user = base;
    // Fixed draw order: changing it changes every subject.
    s.user.mass = draw.truncated(distribution.mass);
    s.user.preferred_speed = draw.truncated(distribution.preferred_speed);
    s.user.velocity_gain = draw.truncated(distribution.velocity_gain);
    s.user.heading_gain = draw.truncated(distribution.heading_gain);
    s.user.reaction_delay_s = draw.truncated(distribution.reaction_delay_s);
    s.user.force_noise_std = draw.truncated(distribution.force_noise_std);
    subjects.push_back(s);
  }
  // Counterbalanced controller order: half of the subjects start with the AC (the odd one out
  // of an odd count by a coin flip), shuffled across subjects.
  Draw order(combine(seed, kOrderTag));
  const std::size_t n = subjects.size();
  std::size_t ac_first = n / 2;
  if (n % 2 == 1 && order.below(2) == 1) ++ac_first;
  std::vector<int> flags(n, 0);
  std::fill(flags.begin(), flags.begin() + static_cast<std::ptrdiff_t>(ac_first), 1);
  order.shuffle(flags);
  for (std::size_t i = 0; i < n; ++i) subjects[i].admittance_first = flags[i] != 0;
  return subjects;
}

const char* toString(ProtocolTask task) {
  return task == ProtocolTask::kCorridor ? "corridor" : "obstacle";
}

bool parseProtocolTask(const std::string& text, ProtocolTask& task) {
  if (text == "corridor") {
    task = ProtocolTask::kCorridor;
  } else if (text == "obstacle") {
    task = ProtocolTask::kObstacle;
  } else {
    return false;
  }
  return true;
}

std::vector<std::string> protocolWorldNames() {
  return {"u_corridor", "ab_none", "ab_front", "ab_45r", "ab_45l"};
}

WorldLibrary loadProtocolWorlds(const std::string& directory) {
  WorldLibrary worlds;
  for (const std::string& name : protocolWorldNames()) {
    worlds[name] = loadWorldFile(directory + "/" + name + ".yaml");
  }
  return worlds;
}

std::uint32_t trialSeed(std::uint64_t protocol_seed, int subject, ControllerKind controller,
                        const std::string& condition, bool reversed, int repetition) {
  std::uint64_t h = combine(protocol_seed, kTrialTag);
  h = combine(h, static_cast<std::uint64_t>(subject));
  h = combine(h, controller == ControllerKind::kCbmpc ? 1u : 2u);
  h = combine(h, hashText(condition));
  h = combine(h, reversed ? 1u : 0u);
  h = combine(h, static_cast<std::uint64_t>(repetition));
  return static_cast<std::uint32_t>(h >> 32);
}

double expectedCost(const PlannedTrial& trial) {
  // Wall seconds measured on one core of the development machine (see the issue): a CB-MPC
  // corridor trial ~75 s simulated at ~15x, an A-to-B one ~17 s at ~30x, the AC ~150x.
  const bool cbmpc = trial.controller == ControllerKind::kCbmpc;
  if (trial.task == ProtocolTask::kCorridor) return cbmpc ? 5.5 : 1.1;
  return cbmpc ? 0.7 : 0.06;
}

ProtocolPlan makePlan(const ProtocolSettings& settings) {
  if (settings.subjects < 1) throw std::invalid_argument("protocol: subjects must be >= 1");
  if (settings.tasks.empty()) throw std::invalid_argument("protocol: no task");
  if (!(settings.corridor_timeout_s > 0.0) || !(settings.obstacle_timeout_s > 0.0)) {
    throw std::invalid_argument("protocol: timeouts must be > 0");
  }
  ProtocolPlan plan;
  plan.subjects = drawSubjects(settings.distribution, settings.subjects, settings.seed,
                               settings.base.user);
  std::vector<ProtocolTask> tasks;  // corridor before obstacle, each at most once
  for (ProtocolTask t : {ProtocolTask::kCorridor, ProtocolTask::kObstacle}) {
    if (std::find(settings.tasks.begin(), settings.tasks.end(), t) != settings.tasks.end()) {
      tasks.push_back(t);
    }
  }
  for (const Subject& subject : plan.subjects) {
    const std::vector<ControllerKind> controllers =
        subject.admittance_first
            ? std::vector<ControllerKind>{ControllerKind::kAdmittance, ControllerKind::kCbmpc}
            : std::vector<ControllerKind>{ControllerKind::kCbmpc, ControllerKind::kAdmittance};
    int position = 0;
    for (ProtocolTask task : tasks) {
      for (std::size_t b = 0; b < controllers.size(); ++b) {
        const ControllerKind controller = controllers[b];
        // The trials of one block (a controller in a task), in a seeded random order.
        struct Cell {
          std::string world;
          bool reversed;
          int repetition;
        };
        std::vector<Cell> cells;
        if (task == ProtocolTask::kCorridor) {
          cells = {{"u_corridor", false, 1}, {"u_corridor", false, 2},
                   {"u_corridor", true, 1}, {"u_corridor", true, 2}};
        } else {
          cells = {{"ab_none", false, 1}, {"ab_front", false, 1}, {"ab_45r", false, 1},
                   {"ab_45l", false, 1}};
        }
        std::uint64_t h = combine(combine(settings.seed, kOrderTag),
                                  static_cast<std::uint64_t>(subject.index));
        h = combine(combine(h, task == ProtocolTask::kCorridor ? 1u : 2u),
                    controller == ControllerKind::kCbmpc ? 1u : 2u);
        Draw order(h);
        order.shuffle(cells);
        for (const Cell& cell : cells) {
          PlannedTrial t;
          t.subject = subject.index;
          t.controller = controller;
          t.task = task;
          t.condition = conditionOfWorld(cell.world);
          t.world = cell.world;
          t.reversed = cell.reversed;
          t.repetition = cell.repetition;
          t.block = static_cast<int>(b) + 1;
          t.position = ++position;
          t.seed = trialSeed(settings.seed, subject.index, controller, t.condition, t.reversed,
                             t.repetition);
          char id[96];
          std::snprintf(id, sizeof id, "s%02d_%s_%s_%s_r%d", subject.index, toString(controller),
                        t.condition.c_str(), t.reversed ? "reverse" : "forward", t.repetition);
          t.id = id;
          t.settings = settings.base;
          t.settings.controller = controller;
          t.settings.behaviour = task == ProtocolTask::kCorridor ? UserBehaviour::kSighted
                                                                 : UserBehaviour::kBlindfolded;
          t.settings.user = trialUser(settings.distribution, subject.user, t.seed);
          t.settings.seed = t.seed;
          t.settings.timeout_s = task == ProtocolTask::kCorridor ? settings.corridor_timeout_s
                                                                 : settings.obstacle_timeout_s;
          plan.trials.push_back(std::move(t));
        }
      }
    }
  }
  return plan;
}

TrialSummary summarize(const PlannedTrial& trial, const TrialResult& result, double wall_s) {
  TrialSummary s;
  s.id = trial.id;
  s.subject = trial.subject;
  s.controller = trial.controller;
  s.task = trial.task;
  s.condition = trial.condition;
  s.world = trial.world;
  s.reversed = trial.reversed;
  s.repetition = trial.repetition;
  s.block = trial.block;
  s.position = trial.position;
  s.seed = trial.seed;
  s.metrics = result.metrics;
  s.collisions = static_cast<int>(result.collisions.size());
  s.reached_goal = result.reached_goal;
  s.time_s = result.duration_s;
  s.path_length_m = result.path_length;
  s.min_clearance_m = result.min_clearance;
  s.max_slack = result.max_slack;
  s.fallbacks = result.fallbacks;
  s.deadline_misses = result.deadline_misses;
  s.shifted_plan_periods = result.shifted_plan_periods;
  s.brakes_below_floor = result.brakes_below_floor;
  s.stopping_guard_periods = result.stopping_guard_periods;
  s.final_distance_m = result.final_distance_to_goal;
  s.solve_p50_ms = percentile(result.solve_times_ms, 0.50);
  s.solve_p99_ms = percentile(result.solve_times_ms, 0.99);
  s.solve_max_ms = result.solve_times_ms.empty()
                       ? 0.0
                       : *std::max_element(result.solve_times_ms.begin(),
                                           result.solve_times_ms.end());
  if (trial.controller == ControllerKind::kCbmpc) {
    const double budget_ms = 1e3 * trial.settings.cbmpc.solver.max_solve_time_s;
    s.budget_steps = static_cast<int>(std::count_if(
        result.solve_times_ms.begin(), result.solve_times_ms.end(),
        [budget_ms](double ms) { return ms >= kBudgetFraction * budget_ms; }));
  }
  s.wall_s = wall_s;
  s.last_fallback = result.last_fallback;
  return s;
}

std::vector<TrialSummary> runTrials(const std::vector<PlannedTrial>& trials,
                                    const WorldLibrary& worlds, int jobs,
                                    const TrialResultCallback& on_result,
                                    const ProgressCallback& on_progress) {
  std::vector<TrialSummary> summaries(trials.size());
  if (trials.empty()) return summaries;
  // Longest expected first (stable: ties keep plan order), so the last trials to start are
  // short ones and the threads finish together. The order of the output is the plan's.
  std::vector<std::size_t> schedule(trials.size());
  std::iota(schedule.begin(), schedule.end(), std::size_t{0});
  std::stable_sort(schedule.begin(), schedule.end(), [&trials](std::size_t a, std::size_t b) {
    return expectedCost(trials[a]) > expectedCost(trials[b]);
  });
  // Reversed worlds are built once, before any thread starts; the library is then read-only.
  std::map<std::string, WorldFile> reversed_worlds;
  for (const PlannedTrial& t : trials) {
    const auto it = worlds.find(t.world);
    if (t.reversed && it != worlds.end() && reversed_worlds.count(t.world) == 0 &&
        it->second.has_goal) {
      reversed_worlds[t.world] = reversed(it->second);
    }
  }

  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= schedule.size()) return;
      const std::size_t i = schedule[k];
      const PlannedTrial& trial = trials[i];
      TrialSummary summary;
      const auto started = std::chrono::steady_clock::now();
      try {
        const auto it = trial.reversed ? reversed_worlds.find(trial.world)
                                       : worlds.find(trial.world);
        if (it == (trial.reversed ? reversed_worlds.end() : worlds.end())) {
          throw std::invalid_argument("world '" + trial.world + "' is not loaded");
        }
        const TrialResult result = runTrial(it->second, trial.settings);
        const double wall = std::chrono::duration<double>(
                                std::chrono::steady_clock::now() - started)
                                .count();
        summary = summarize(trial, result, wall);
        if (on_result) {
          try {
            on_result(trial, result);
          } catch (const std::exception& e) {
            summary.error = std::string("result callback: ") + e.what();
          }
        }
      } catch (const std::exception& e) {
        summary = summarize(trial, TrialResult(), 0.0);
        summary.error = e.what();
      }
      summaries[i] = summary;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (on_progress) on_progress(done, trials.size(), summaries[i]);
    }
  };
  const std::size_t threads =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), trials.size());
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  return summaries;
}

std::string summaryCsvHeader() {
  return "trial_id,subject,controller,task,condition,world,direction,repetition,block,position,"
         "seed,E_L,E_A,J_mean,W_plus,W_minus,collisions,reached_goal,time_s,path_length_m,"
         "rotation_rad,min_clearance_m,max_slack,fallbacks,final_distance_m,error";
}

std::string summaryCsvRow(const TrialSummary& s) {
  std::ostringstream os;
  os << s.id << ',' << s.subject << ',' << toString(s.controller) << ',' << toString(s.task)
     << ',' << s.condition << ',' << s.world << ',' << (s.reversed ? "reverse" : "forward") << ','
     << s.repetition << ',' << s.block << ',' << s.position << ',' << s.seed << ','
     << num(s.metrics.linear_energy) << ',' << num(s.metrics.angular_energy) << ','
     << num(s.metrics.mean_jerk) << ',' << num(s.metrics.positive_work) << ','
     << num(s.metrics.negative_work) << ',' << s.collisions << ',' << (s.reached_goal ? 1 : 0)
     << ',' << num(s.time_s) << ',' << num(s.path_length_m) << ',' << num(s.metrics.rotation)
     << ',' << num(s.min_clearance_m) << ',' << num(s.max_slack) << ',' << s.fallbacks << ','
     << num(s.final_distance_m) << ',' << quoted(s.error);
  return os.str();
}

std::string timingCsvHeader() {
  return "trial_id,solve_p50_ms,solve_p99_ms,solve_max_ms,budget_steps,wall_s,last_fallback";
}

std::string timingCsvRow(const TrialSummary& s) {
  std::ostringstream os;
  os << s.id << ',' << format("%.4f", s.solve_p50_ms) << ',' << format("%.4f", s.solve_p99_ms)
     << ',' << format("%.4f", s.solve_max_ms) << ',' << s.budget_steps << ','
     << format("%.3f", s.wall_s) << ',' << quoted(s.last_fallback);
  return os.str();
}

std::string subjectCsvHeader() {
  return "subject,controller_order,mass_kg,preferred_speed_mps,velocity_gain_Nspm,"
         "heading_gain_Nmprad,reaction_delay_s,force_noise_std_N";
}

std::string subjectCsvRow(const Subject& s) {
  std::ostringstream os;
  os << s.index << ',' << (s.admittance_first ? "admittance-cbmpc" : "cbmpc-admittance") << ','
     << num(s.user.mass) << ',' << num(s.user.preferred_speed) << ','
     << num(s.user.velocity_gain) << ',' << num(s.user.heading_gain) << ','
     << num(s.user.reaction_delay_s) << ',' << num(s.user.force_noise_std);
  return os.str();
}

}  // namespace sim
}  // namespace iwander_cbmpc
