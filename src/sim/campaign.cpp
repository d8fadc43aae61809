#include "iwander_cbmpc/sim/campaign.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>

namespace iwander_cbmpc {
namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The footprint's full width: the narrowest gap the walker can pass straight through [m].
constexpr double kWalkerWidth = 0.80;

struct Random {
  explicit Random(std::uint64_t seed) : rng(static_cast<std::mt19937::result_type>(seed)) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
  bool coin() { return integer(0, 1) == 1; }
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
      const double width = r.uniform(1.1, 1.6);
      addCorridor(f.world, 0.8, 6.8, 0.0, width);
      f.goal = Point2(7.6, 0.0);
      if (r.coin() && width - 0.1 >= kWalkerWidth + 0.05) {
        // A box against one wall, leaving the walker's width plus 5 cm at least.
        const double side = r.coin() ? 1.0 : -1.0;
        const double depth = r.uniform(0.1, width - kWalkerWidth - 0.05);
        f.world.addBox(Point2(r.uniform(2.5, 5.0), side * (0.5 * width - 0.5 * depth)),
                       r.uniform(0.2, 0.6), depth);
      }
      f.route = {Point2(7.6, 0.0)};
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
      f.world.addBox(Point2(r.uniform(2.0, 3.2), r.uniform(-0.6, 0.6)), r.uniform(0.3, 1.2),
                     r.uniform(0.3, 1.2), r.uniform(0.0, kPi));
      break;
    case WorldKind::kCluster: {
      const Point2 centre(r.uniform(2.2, 3.0), r.uniform(-0.5, 0.5));
      const int n = r.integer(3, 5);
      for (int i = 0; i < n; ++i) {
        f.world.addBox(centre + Point2(r.uniform(-0.6, 0.6), r.uniform(-0.6, 0.6)),
                       r.uniform(0.2, 0.5), r.uniform(0.2, 0.5), r.uniform(0.0, kPi));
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
        const Point2 c(r.uniform(1.3, 4.0), r.uniform(-2.0, 2.0));
        if (r.coin()) {
          f.world.addCircle(c, r.uniform(0.1, 0.3));
        } else {
          f.world.addBox(c, r.uniform(0.2, 0.6), r.uniform(0.2, 0.6), r.uniform(0.0, kPi));
        }
      }
      break;
    }
  }
  return f;
}

std::string unreached(const TrialSummary& s, const CampaignEpisode& e) {
  if (s.reached_goal || !s.error.empty()) return "";
  return discPathExists(e.world.world, e.world.start.head<2>(), e.world.goal, 0.5 * kWalkerWidth)
             ? "not explained"
             : "blocked";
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

bool discPathExists(const World& world, const Point2& from, const Point2& to, double radius,
                    double cell) {
  double lo_x = std::min(from.x(), to.x()), hi_x = std::max(from.x(), to.x());
  double lo_y = std::min(from.y(), to.y()), hi_y = std::max(from.y(), to.y());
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
  lo_x -= 2.0, lo_y -= 2.0, hi_x += 2.0, hi_y += 2.0;
  const int nx = static_cast<int>(std::ceil((hi_x - lo_x) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi_y - lo_y) / cell)) + 1;
  // The disc is free where the world is farther than its radius from its centre (the
  // clearance of a vanishing footprint at the cell centre).
  FootprintSettings point;
  point.half_length = 1e-6;
  point.half_width = 1e-6;
  const auto free = [&](int i, int j) {
    const WorldPose p(lo_x + i * cell, lo_y + j * cell, 0.0);
    return world.clearance(p, point) > radius;
  };
  const auto index = [&](const Point2& p) {
    return std::make_pair(static_cast<int>(std::lround((p.x() - lo_x) / cell)),
                          static_cast<int>(std::lround((p.y() - lo_y) / cell)));
  };
  const auto [si, sj] = index(from);
  const auto [gi, gj] = index(to);
  if (!free(si, sj) || !free(gi, gj)) return false;
  std::vector<char> seen(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0);
  std::deque<std::pair<int, int>> queue{{si, sj}};
  seen[static_cast<std::size_t>(si) * ny + sj] = 1;
  const int steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    if (i == gi && j == gj) return true;
    for (const auto& d : steps) {
      const int a = i + d[0], b = j + d[1];
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      char& s = seen[static_cast<std::size_t>(a) * ny + b];
      if (s) continue;
      s = 1;
      if (free(a, b)) queue.emplace_back(a, b);
    }
  }
  return false;
}

std::vector<EpisodeOutcome> runCampaign(const CampaignSettings& settings,
                                        const ProgressCallback& on_progress) {
  std::vector<EpisodeOutcome> out(static_cast<std::size_t>(std::max(0, settings.episodes)));
  WorldLibrary worlds;
  std::vector<PlannedTrial> trials;
  for (int k = 0; k < settings.episodes; ++k) {
    EpisodeOutcome& o = out[static_cast<std::size_t>(k)];
    o.episode = makeEpisode(settings.seed, k + 1);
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
      t.settings.record_samples = false;
      t.settings.cbmpc.solver.max_solve_time_s = settings.max_solve_time_s;
      trials.push_back(t);
    }
  }
  const std::vector<TrialSummary> summaries =
      runTrials(trials, worlds, settings.jobs, {}, on_progress);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].cbmpc = summaries[2 * k];
    out[k].admittance = summaries[2 * k + 1];
    out[k].cbmpc_unreached = unreached(out[k].cbmpc, out[k].episode);
    out[k].admittance_unreached = unreached(out[k].admittance, out[k].episode);
  }
  return out;
}

}  // namespace sim
}  // namespace iwander_cbmpc
