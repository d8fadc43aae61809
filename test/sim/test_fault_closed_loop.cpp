// Fault injection without ROS: the solver fails on every step for 1.5 s in the closed loop of a
// blindfolded user walking in free space at 0.8 m/s (base, user and controller of the
// simulator); the jerk-limited stop from there takes 1.05 s. The walker must brake at once,
// within the braking limits, come to rest, and walk on when the solver recovers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/simulated_user.h"

#include "failing_solver.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::sim;

using testing_support::FailingWhileFlagged;

TEST(FaultClosedLoop, SolverFailingBrakesWithinLimitsToRestThenResumes) {
  CbmpcSettings settings;
  settings.solver.max_solve_time_s = 2.0;  // timing belongs to the benchmarks
  bool fail = false;
  CbmpcController controller(settings, std::make_unique<FailingWhileFlagged>(settings, &fail));
  const double T = settings.ocp.step_s;
  const double kFaultStart = 3.0, kFaultEnd = 4.5;
  SimulatedUserSettings user_settings;
  user_settings.blocked_time_s = 5.0;  // the user keeps pushing ahead through the fault
  SimulatedUser user = SimulatedUser::blindfolded(user_settings, Point2(20.0, 0.0));
  World free_space;
  OmniBase base(OmniBaseSettings(), settings.footprint, WorldPose::Zero(), 0.0);

  struct Step {
    double t;
    Input command;
    StepOutcome outcome;
    FallbackReason reason;
  };
  std::vector<Step> steps;
  Wrench wrench = user.wrench(0.0, base.pose(), base.velocity());
  for (int k = 0; k < 80; ++k) {
    const double t = k * T;
    fail = t >= kFaultStart - 1e-9 && t < kFaultEnd - 1e-9;
    StepInput in;
    in.wrench = wrench;
    in.velocity = base.velocity();
    const StepResult& r = controller.step(in);
    ASSERT_TRUE(r.command.allFinite());
    steps.push_back({t, r.command, r.outcome, r.reason});
    for (int j = 0; j < 4; ++j) {
      base.step(free_space, r.command, T / 4);
      wrench = user.wrench(t + (j + 1) * T / 4, base.pose(), base.velocity());
    }
  }

  const auto at = [&](double t) {
    return std::find_if(steps.begin(), steps.end(), [t](const Step& s) { return s.t >= t - 1e-9; });
  };
  const auto first_fault = at(kFaultStart);
  const auto recovered = at(kFaultEnd);
  ASSERT_GT(std::prev(first_fault)->command.x(), 0.3) << "walking when the fault starts";
  // Every failing step brakes with the solver failure as its reason, from the first one on.
  for (auto s = first_fault; s != recovered; ++s) {
    EXPECT_EQ(s->outcome, StepOutcome::kFallback) << s->t;
    EXPECT_EQ(s->reason, FallbackReason::kSolverFailure) << s->t;
  }
  // The braking profile: speed falls, |du/dt| <= deceleration, |d2u/dt2| <= jerk from the
  // second braking step on (the first may cut a positive acceleration at once), at rest
  // within the fault.
  bool at_rest = false;
  for (auto s = first_fault; s != recovered; ++s) {
    const Input& u1 = std::prev(s)->command;
    const Input& u2 = std::prev(s, 2)->command;
    for (int d = 0; d < 3; ++d) {
      EXPECT_LE(std::abs(s->command[d]), std::abs(u1[d]) + 1e-12) << s->t;
      EXPECT_LE(std::abs(s->command[d] - u1[d]) / T, settings.braking.deceleration[d] + 1e-9)
          << s->t;
      if (s - first_fault >= 2) {
        EXPECT_LE(std::abs(s->command[d] - 2 * u1[d] + u2[d]) / (T * T),
                  settings.braking.jerk[d] + 1e-6)
            << s->t << " channel " << d;
      }
    }
    at_rest = at_rest || s->command.isZero();
  }
  EXPECT_TRUE(at_rest) << "not at rest after 1.5 s of braking";
  // Recovery: solved again at once, walking again within 2 s.
  EXPECT_EQ(recovered->outcome, StepOutcome::kSolved);
  const auto walking = std::find_if(recovered, steps.end(),
                                    [](const Step& s) { return s.command.x() > 0.2; });
  ASSERT_NE(walking, steps.end());
  EXPECT_LE(walking->t - kFaultEnd, 2.0);
}

}  // namespace
