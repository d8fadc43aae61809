#include "iwander_cbmpc/sim/campaign.h"

#include <algorithm>
#include <utility>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A sighted user walks the centre of the gap beside a box in a corridor from this far before
// the box [m] (a person lines up with a narrow passage before entering it).
constexpr double kLineUpDistance = 1.0;

struct Random {
  explicit Random(std::uint64_t seed) : rng(static_cast<std::mt19937::result_type>(seed)) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
  bool coin() { return integer(0, 1) == 1; }
  // x first, then y. Every draw is its own statement: the order in which a function's
  // arguments are evaluated is unspecified, and an episode must not depend on the compiler.
  Point2 point(double x_lo, double x_hi, double y_lo, double y_hi) {
    const double x = uniform(x_lo, x_hi);
    return Point2(x, uniform(y_lo, y_hi));
  }
  // A box at `centre` with sides drawn from [lo, hi] (x, then y) and a yaw in [0, pi).
  void addBox(World& w, const Point2& centre, double lo, double hi) {
    const double size_x = uniform(lo, hi);
    const double size_y = uniform(lo, hi);
    w.addBox(centre, size_x, size_y, uniform(0.0, kPi));
  }
  std::mt19937 rng;
};

// A corridor along +x of width w from x0 to x1, centred on y = yc: two walls.
void addCorridor(World& w, double x0, double x1, double yc, double width) {
  w.addWall(Point2(x0, yc - 0.5 * width), Point2(x1, yc - 0.5 * width));
  w.addWall(Point2(x0, yc + 0.5 * width), Point2(x1, yc + 0.5 * width));
}

// Nothing may touch the footprint at A or a disc of 0.7 m around B (the walker arrives in any
// heading).
bool endsFree(const WorldFile& f) {
  const FootprintSettings footprint;
  if (f.world.clearance(f.start, footprint) < 0.15) return false;
  for (double th = 0.0; th < kPi; th += kPi / 4) {
    if (f.world.collides(WorldPose(f.goal.x(), f.goal.y(), th), footprint)) return false;
  }
  return true;
}

WorldFile drawWorld(Random& r, WorldKind kind) {
  WorldFile f;
  f.start = WorldPose(0.0, 0.0, 0.0);
  f.has_goal = true;
  f.goal = Point2(5.0, 0.0);
  switch (kind) {
    case WorldKind::kCorridor: {
      const FootprintSettings footprint;
      const double walker_width = 2.0 * footprint.half_width;
      const double width = r.uniform(1.1, 1.6);
      addCorridor(f.world, 0.8, 6.8, 0.0, width);
      f.goal = Point2(7.6, 0.0);
      f.route.clear();
      if (r.coin() && width - 0.1 >= walker_width + 0.05) {
        // A box against one wall, leaving the walker's width plus 5 cm at least.
        const double side = r.coin() ? 1.0 : -1.0;
        const double depth = r.uniform(0.1, width - walker_width - 0.05);
        const double x = r.uniform(2.5, 5.0);
        const double length = r.uniform(0.2, 0.6);
        f.world.addBox(Point2(x, side * (0.5 * width - 0.5 * depth)), length, depth);
        // The sighted user sees the box and walks the middle of the gap beside it, from
        // kLineUpDistance before it until the walker's back is past it (the user switches to
        // the next waypoint within waypoint_tolerance of one: 0.3 m, plus 0.1 m to spare).
        const double gap_centre = -side * 0.5 * depth;
        const double tolerance = SimulatedUserSettings().waypoint_tolerance + 0.1;
        f.route.push_back(
            Point2(x - 0.5 * length - footprint.half_length - kLineUpDistance, gap_centre));
        f.route.push_back(
            Point2(x + 0.5 * length + footprint.half_length + tolerance, gap_centre));
      }
      f.route.push_back(f.goal);
      break;
    }
    case WorldKind::kDoorway: {
      const double door = r.uniform(0.9, 1.4);
      const double offset = r.uniform(-0.4, 0.4);
      const double x = r.uniform(2.0, 3.0);
      f.world.addWall(Point2(x, -4.0), Point2(x, offset - 0.5 * door), 0.1);
      f.world.addWall(Point2(x, offset + 0.5 * door), Point2(x, 4.0), 0.1);
      break;
    }
    case WorldKind::kBox:
      r.addBox(f.world, r.point(2.0, 3.2, -0.6, 0.6), 0.3, 1.2);
      break;
    case WorldKind::kCluster: {
      const Point2 centre = r.point(2.2, 3.0, -0.5, 0.5);
      const int n = r.integer(3, 5);
      for (int i = 0; i < n; ++i) {
        r.addBox(f.world, centre + r.point(-0.6, 0.6, -0.6, 0.6), 0.2, 0.5);
      }
      break;
    }
    case WorldKind::kLCorner: {
      // Leg 1 along +x to x = 4.8, then a turn left (+y) or right (-y) for 3 m.
      const double w = r.uniform(1.2, 1.6);
      const double s = r.coin() ? 1.0 : -1.0;
      const double h = 0.5 * w;
      const double corner = 4.8;
      // Outer wall: along leg 1 on the outside, across the end, up the outside of leg 2.
      f.world.addWall(Point2(0.8, -s * h), Point2(corner + h, -s * h));
      f.world.addWall(Point2(corner + h, -s * h), Point2(corner + h, s * (h + 3.0)));
      // Inner wall: along leg 1 on the inside, then up the inside of leg 2.
      f.world.addWall(Point2(0.8, s * h), Point2(corner - h, s * h));
      f.world.addWall(Point2(corner - h, s * h), Point2(corner - h, s * (h + 3.0)));
      f.goal = Point2(corner, s * (h + 3.6));
      f.route = {Point2(corner, 0.0), f.goal};
      break;
    }
    case WorldKind::kClutter: {
      const int n = r.integer(6, 10);
      for (int i = 0; i < n; ++i) {
        const Point2 c = r.point(1.3, 4.0, -2.0, 2.0);
        if (r.coin()) {
          f.world.addCircle(c, r.uniform(0.1, 0.3));
        } else {
          r.addBox(f.world, c, 0.2, 0.6);
        }
      }
      break;
    }
  }
  return f;
}

// The user pushed for less than this share of the last 5 s: the user stopped, not the walker.
constexpr double kStoppedPushFraction = 0.5;

// Whether the walker's footprint can get from A to B in episode `e` at all, keeping the
// controller's safety margin.
bool pathExists(const CampaignEpisode& e, const CbmpcSettings& controller) {
  return footprintPathExists(e.world.world, e.world.start, e.world.goal, controller.footprint,
                             controller.ocp.safety_margin);
}

std::string unreached(const TrialSummary& s, const StallReport& stalls, bool path_exists) {
  if (s.reached_goal || !s.error.empty()) return "";
  if (!path_exists) return kUnreachedBlocked;
  if (stalls.free_space_freezes > 0) return kUnreachedFreeFreeze;
  if (stalls.freezes > 0) return kUnreachedObstacleFreeze;
  if (stalls.final_push_fraction < kStoppedPushFraction) return kUnreachedUserStopped;
  if (stalls.held_s > 0.0) return kUnreachedHeld;
  return kUnreachedMoving;
}

}  // namespace

const char* toString(WorldKind kind) {
  switch (kind) {
    case WorldKind::kCorridor: return "corridor";
    case WorldKind::kDoorway: return "doorway";
    case WorldKind::kBox: return "box";
    case WorldKind::kCluster: return "cluster";
    case WorldKind::kLCorner: return "l_corner";
    case WorldKind::kClutter: return "clutter";
  }
  return "unknown";
}

CampaignEpisode makeEpisode(std::uint64_t seed, int index) {
  CampaignEpisode e;
  e.index = index;
  // One generator per episode, seeded from (seed, index): an episode does not depend on the
  // others or on the number of episodes.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index), 0x1c0ffeeu};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  Random r((static_cast<std::uint64_t>(words[0]) << 32) | words[1]);
  e.seed = words[0];
  e.kind = static_cast<WorldKind>(r.integer(0, 5));
  e.behaviour = (e.kind == WorldKind::kCorridor || e.kind == WorldKind::kLCorner)
                    ? UserBehaviour::kSighted
                    : UserBehaviour::kBlindfolded;
  for (int attempt = 0; attempt < 100; ++attempt) {
    e.world = drawWorld(r, e.kind);
    if (endsFree(e.world)) break;
  }
  if (!endsFree(e.world)) throw std::runtime_error("campaign: no free start and goal drawn");
  e.world.name = "ep" + std::to_string(index);
  e.subject = drawSubjects(SubjectDistribution(), 1, words[1]).front();
  e.subject.index = index;
  return e;
}

bool footprintPathExists(const World& world, const WorldPose& start, const Point2& goal,
                         const FootprintSettings& footprint, double margin, double cell,
                         int headings) {
  if (!(cell > 0.0) || !(margin >= 0.0) || headings < 1 || !start.allFinite() ||
      !goal.allFinite()) {
    throw std::invalid_argument("footprintPathExists: cell > 0, margin >= 0, headings >= 1");
  }
  // The walker's circumradius, so that the searched area goes around every obstacle.
  const double reach = std::hypot(footprint.half_length, footprint.half_width) + 2.0 * cell;
  double lo_x = std::min(start.x(), goal.x()), hi_x = std::max(start.x(), goal.x());
  double lo_y = std::min(start.y(), goal.y()), hi_y = std::max(start.y(), goal.y());
  for (const Obstacle& o : world.obstacles()) {
    for (const Point2& p : o.outline) {
      lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
      lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
    }
    if (o.type == ObstacleType::kCircle) {
      lo_x = std::min(lo_x, o.center.x() - o.radius), hi_x = std::max(hi_x, o.center.x() + o.radius);
      lo_y = std::min(lo_y, o.center.y() - o.radius), hi_y = std::max(hi_y, o.center.y() + o.radius);
    }
  }
  for (const OccupancyGrid& g : world.grids()) {
    // The grid's own corners: its cells' outer corners.
    for (const auto& [col, row] : {std::pair<int, int>{0, 0}, {g.width() - 1, g.height() - 1},
                                   {0, g.height() - 1}, {g.width() - 1, 0}}) {
      for (const Point2& p : g.cellOutline(col, row)) {
        lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
        lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
      }
    }
  }
  // The grid is anchored at the start so that the start pose is a grid node.
  const int below_x = static_cast<int>(std::ceil((start.x() - (lo_x - reach)) / cell));
  const int below_y = static_cast<int>(std::ceil((start.y() - (lo_y - reach)) / cell));
  const double x0 = start.x() - below_x * cell, y0 = start.y() - below_y * cell;
  const int nx = static_cast<int>(std::ceil((hi_x + reach - x0) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi_y + reach - y0) / cell)) + 1;
  const std::size_t per_heading = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  // 0 unknown, 1 free and queued, 2 occupied; evaluated lazily (most cells are never reached).
  std::vector<unsigned char> state(per_heading * static_cast<std::size_t>(headings), 0);
  const auto at = [&](int i, int j, int k) {
    return static_cast<std::size_t>(k) * per_heading + static_cast<std::size_t>(i) * ny + j;
  };
  const auto pose = [&](int i, int j, int k) {
    return WorldPose(x0 + i * cell, y0 + j * cell, start.z() + 2.0 * kPi * k / headings);
  };
  const auto centreAtGoal = [&](int i, int j) {
    return std::hypot(x0 + i * cell - goal.x(), y0 + j * cell - goal.y()) <= cell;
  };
  if (world.clearance(start, footprint) <= margin) return false;
  std::deque<std::array<int, 3>> queue{{below_x, below_y, 0}};
  state[at(below_x, below_y, 0)] = 1;
  const int moves[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!queue.empty()) {
    const auto [i, j, k] = queue.front();
    queue.pop_front();
    if (centreAtGoal(i, j)) return true;
    for (const auto& m : moves) {
      const int a = i + m[0], b = j + m[1], c = ((k + m[2]) % headings + headings) % headings;
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      unsigned char& st = state[at(a, b, c)];
      if (st != 0) continue;
      st = world.clearance(pose(a, b, c), footprint) > margin ? 1 : 2;
      if (st == 1) queue.push_back({a, b, c});
    }
  }
  return false;
}

std::vector<EpisodeOutcome> runCampaign(const CampaignSettings& settings,
                                        const ProgressCallback& on_progress,
                                        const TrialResultCallback& on_result) {
  std::vector<int> indices = settings.only;
  if (indices.empty()) {
    for (int k = 1; k <= settings.episodes; ++k) indices.push_back(k);
  }
  std::vector<EpisodeOutcome> out(indices.size());
  WorldLibrary worlds;
  std::vector<PlannedTrial> trials;
  std::vector<int> sorted = indices;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    throw std::invalid_argument("campaign: an episode is listed twice");
  }
  for (std::size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] < 1) throw std::invalid_argument("campaign: episode indices start at 1");
    EpisodeOutcome& o = out[k];
    o.episode = makeEpisode(settings.seed, indices[k]);
    worlds[o.episode.world.name] = o.episode.world;
    for (ControllerKind c : {ControllerKind::kCbmpc, ControllerKind::kAdmittance}) {
      PlannedTrial t;
      t.id = o.episode.world.name + "_" + toString(c);
      t.subject = o.episode.index;
      t.controller = c;
      t.task = ProtocolTask::kObstacle;
      t.condition = toString(o.episode.kind);
      t.world = o.episode.world.name;
      t.seed = o.episode.seed;
      t.settings.controller = c;
      t.settings.behaviour = o.episode.behaviour;
      t.settings.user = o.episode.subject.user;
      t.settings.seed = o.episode.seed;
      t.settings.timeout_s = settings.timeout_s;
      t.settings.record_samples = true;  // for the stall analysis
      t.settings.cbmpc = settings.cbmpc;
      t.settings.cbmpc.solver.max_solve_time_s = settings.max_solve_time_s;
      t.settings.latency_injection = settings.latency_injection;
      trials.push_back(t);
    }
  }
  // Each trial's stall report goes to its own slot, written by the one worker that ran it.
  std::map<std::string, std::size_t> slot;
  for (std::size_t i = 0; i < trials.size(); ++i) slot[trials[i].id] = i;
  std::vector<StallReport> stalls(trials.size());
  // Per episode: 0 not searched, 1 a path exists, 2 blocked. Searched on the worker thread of
  // the first trial that did not reach B (a search takes up to a few seconds); the lock only
  // guards the flag, and two workers racing on one episode compute the same answer.
  std::vector<int> path(out.size(), 0);
  std::mutex path_mutex;
  const auto analyse = [&](const PlannedTrial& trial, const TrialResult& result) {
    const std::size_t i = slot.at(trial.id);
    stalls[i] = analyseStalls(worlds.at(trial.world).world, trial.settings.cbmpc, result.samples);
    if (!result.reached_goal) {
      const std::size_t k = i / 2;
      bool searched;
      {
        std::lock_guard<std::mutex> lock(path_mutex);
        searched = path[k] != 0;
      }
      if (!searched) {
        const int found = pathExists(out[k].episode, trial.settings.cbmpc) ? 1 : 2;
        std::lock_guard<std::mutex> lock(path_mutex);
        path[k] = found;
      }
    }
    if (on_result) on_result(trial, result);
  };
  const std::vector<TrialSummary> summaries =
      runTrials(trials, worlds, settings.jobs, analyse, on_progress);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].cbmpc = summaries[2 * k];
    out[k].admittance = summaries[2 * k + 1];
    out[k].cbmpc_stalls = stalls[2 * k];
    out[k].admittance_stalls = stalls[2 * k + 1];
    // A trial that threw has no result and so no search; its "unreached" stays empty.
    const bool path_exists = path[k] != 2;
    out[k].cbmpc_unreached = unreached(out[k].cbmpc, out[k].cbmpc_stalls, path_exists);
    out[k].admittance_unreached =
        unreached(out[k].admittance, out[k].admittance_stalls, path_exists);
  }
  return out;
}

}  // namespace sim
}  // namespace iwander_cbmpc
