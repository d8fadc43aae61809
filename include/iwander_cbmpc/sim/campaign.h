// Randomised safety campaign: seeded random worlds and users, both
// controllers, and the figures that say whether the CB-MPC kept everybody safe.
//
// Each episode draws one world kind and its dimensions (all in the world frame, A at the
// origin facing +x, B about 5 m ahead unless said otherwise):
//   corridor   straight, 1.1 .. 1.6 m wide, 6 m long, sometimes a box inside; sighted user
//              walking its centre line, or the middle of the gap beside the box from 1 m
//              before it until the walker is past it
//   doorway    a wall across the A-B line with a door 0.9 .. 1.4 m wide, offset; blindfolded
//   box        one box 0.3 .. 1.2 m, any yaw, near the A-B line; blindfolded
//   cluster    3 .. 5 boxes around one spot near the line; blindfolded
//   l_corner   an L-shaped corridor 1.2 .. 1.6 m wide, 4 m then 3 m after a left or right
//              turn; sighted user along its centre line
//   clutter    6 .. 10 circles and boxes scattered between A and B, none on A or B;
//              blindfolded
// and a user from the protocol's subject distribution (sim/protocol.h). Start and B are
// always free. Every random draw is a statement of its own, so that an episode does not depend
// on the compiler's order of evaluating function arguments.
//
// Every trial's stalls are analysed (sim/stall_analysis.h), and an episode that does not reach
// B gets the first of these that holds:
//   blocked               no collision-free path exists for the walker's footprint from A to B
//                         (footprintPathExists): the way is narrower than the walker;
//   freeze in free space  a freeze (sim/stall_analysis.h: the walker stood still while the
//                         user pushed and the user's intended motion was free) with nothing
//                         within 0.3 m of the walker: a defect, the target is none;
//   freeze at an obstacle a freeze within 0.3 m of an obstacle: the user's motion was free
//                         (along a wall, or turning away from it) and the walker did not
//                         follow; a defect as well, counted apart;
//   user stopped          the user pushed in less than half of the last 5 s (a sighted user
//                         stops before what it sees in its way);
//   held at obstacles     every stall was the user pushing into an obstacle, which the CBFs
//                         kept the walker off (a reactive layer does not find the way around
//                         for a blindfolded user);
//   moving at timeout     none of these: the walker never stalled and was still on its way.
// Freezes are counted in every episode, reached or not: a freeze that the user later escaped is
// still a defect.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "iwander_cbmpc/sim/protocol.h"
#include "iwander_cbmpc/sim/stall_analysis.h"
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

/// True when the rectangle `footprint` can move from `start` until its centre is within `cell`
/// of `goal` keeping more than `margin` [m] from the world: breadth-first search over poses on
/// a grid of `cell` [m] in x and y (anchored at the start) and `headings` headings, moving one
/// cell in x or y or one heading step at a time (an omnidirectional base), over the bounding
/// box of start, goal and obstacles grown by the footprint's circumradius. Only grid poses are
/// checked: between two of them the footprint sweeps at most cell / 2 (translation) or
/// r (1 - cos(pi / headings)) (rotation, r the circumradius: 2 mm for 36) beyond both, which
/// the margin covers for the defaults. Throws std::invalid_argument unless cell > 0,
/// margin >= 0, headings >= 1 and start and goal are finite.
bool footprintPathExists(const World& world, const WorldPose& start, const Point2& goal,
                         const FootprintSettings& footprint, double margin,
                         double cell = 0.05, int headings = 36);

/// The reasons an episode did not reach B, in the order they are tested (see above).
constexpr const char* kUnreachedBlocked = "blocked";
constexpr const char* kUnreachedFreeFreeze = "freeze in free space";
constexpr const char* kUnreachedObstacleFreeze = "freeze at an obstacle";
constexpr const char* kUnreachedUserStopped = "user stopped";
constexpr const char* kUnreachedHeld = "held at obstacles";
constexpr const char* kUnreachedMoving = "moving at timeout";

struct CampaignSettings {
  std::uint64_t seed = 1;
  int episodes = 50;
  /// When not empty: run exactly these episode indices (1-based, each once, e.g. to look at
  /// one again) instead of 1 .. episodes; runCampaign throws std::invalid_argument otherwise.
  std::vector<int> only;
  int jobs = 2;
  double timeout_s = 90.0;
  /// The CB-MPC's settings in every trial; max_solve_time_s below replaces their budget.
  CbmpcSettings cbmpc;
  double max_solve_time_s = 0.05;  ///< the controller's budget
  /// Seeded solve latency in every CB-MPC trial (supervisor/solve_latency_injection.h); off
  /// unless its probability is > 0. Each episode mixes its own seed in.
  supervisor::LatencyInjectionSettings latency_injection;
};

struct EpisodeOutcome {
  CampaignEpisode episode;
  TrialSummary cbmpc;
  TrialSummary admittance;
  StallReport cbmpc_stalls;
  StallReport admittance_stalls;
  std::string cbmpc_unreached;       ///< "" when reached (or an error), else a kUnreached*
  std::string admittance_unreached;
};

/// Runs every episode with both controllers on `jobs` threads; `on_result` and `on_progress`
/// as in runTrials (trial ids are "ep<index>_cbmpc" and "ep<index>_admittance").
std::vector<EpisodeOutcome> runCampaign(const CampaignSettings& settings,
                                        const ProgressCallback& on_progress = {},
                                        const TrialResultCallback& on_result = {});

}  // namespace sim
}  // namespace iwander_cbmpc
