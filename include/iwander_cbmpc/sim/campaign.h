// Randomised safety campaign (issue 6, item 4): seeded random worlds and users, both
// controllers, and the figures that say whether the CB-MPC kept everybody safe.
//
// Each episode draws one world kind and its dimensions (all in the world frame, A at the
// origin facing +x, B about 5 m ahead unless said otherwise):
//   corridor   straight, 1.1 .. 1.6 m wide, 6 m long, sometimes a box inside; sighted user
//   doorway    a wall across the A-B line with a door 0.9 .. 1.4 m wide, offset; blindfolded
//   box        one box 0.3 .. 1.2 m, any yaw, near the A-B line; blindfolded
//   cluster    3 .. 5 boxes around one spot near the line; blindfolded
//   l_corner   an L-shaped corridor 1.2 .. 1.6 m wide, 4 m then 3 m after a left or right
//              turn; sighted user along its centre line
//   clutter    6 .. 10 circles and boxes scattered between A and B, none on A or B;
//              blindfolded
// and a user from the protocol's subject distribution (sim/protocol.h). Start and B are
// always free. An episode that does not reach B is classified: `blocked` when no path exists
// for a disc of the walker's width (0.80 m) from A to B on a 5 cm grid (the gap is narrower
// than the walker), otherwise `not explained` (the walker had room and still did not get
// there: a freeze or a timeout to look at).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "iwander_cbmpc/sim/protocol.h"
#include "iwander_cbmpc/sim/walker_simulation.h"

namespace iwander_cbmpc {
namespace sim {

enum class WorldKind { kCorridor, kDoorway, kBox, kCluster, kLCorner, kClutter };
const char* toString(WorldKind kind);

struct CampaignEpisode {
  int index = 0;
  WorldKind kind = WorldKind::kBox;
  UserBehaviour behaviour = UserBehaviour::kBlindfolded;
  WorldFile world;       ///< named "ep<index>"
  Subject subject;       ///< the user
  std::uint32_t seed = 0;
};

/// Episode `index` of the campaign with seed `seed`: the same pair gives the same episode.
CampaignEpisode makeEpisode(std::uint64_t seed, int index);

/// True when a disc of `radius` [m] can move from `from` to `to` without touching the world,
/// searched on a grid of `cell` [m] over the bounding box of the world plus 2 m.
bool discPathExists(const World& world, const Point2& from, const Point2& to, double radius,
                    double cell = 0.05);

struct CampaignSettings {
  std::uint64_t seed = 1;
  int episodes = 50;
  int jobs = 2;
  double timeout_s = 90.0;
  double max_solve_time_s = 0.05;  ///< the controller's budget
};

struct EpisodeOutcome {
  CampaignEpisode episode;
  TrialSummary cbmpc;
  TrialSummary admittance;
  std::string cbmpc_unreached;       ///< "", "blocked" or "not explained"
  std::string admittance_unreached;
};

/// Runs every episode with both controllers on `jobs` threads; `on_progress` as in runTrials.
std::vector<EpisodeOutcome> runCampaign(const CampaignSettings& settings,
                                        const ProgressCallback& on_progress = {});

}  // namespace sim
}  // namespace iwander_cbmpc
