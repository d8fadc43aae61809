// The supervisor in the closed loop at a wall: a user pushes the walker at 40 N toward a wall
// 1.0 m ahead of its front face; after 1 s (the walker rolling at its approach speed) one fault
// is switched on and stays on. For every fault class the walker must never touch the wall, and
// the supervisor must say why it did what it did. Base, LiDARs and wall are the simulator's
// (sim/), the supervisor is the one the node runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "iwander_cbmpc/sim/lidar_sim.h"
#include "iwander_cbmpc/sim/omni_base.h"
#include "iwander_cbmpc/sim/world.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

#include "failing_solver.h"

namespace {

using namespace iwander_cbmpc;
using namespace iwander_cbmpc::supervisor;

constexpr double kFaultStart = 1.0;  // [s]
constexpr double kWallAhead = 1.0;   // front face to wall [m]

struct Period {
  double t = 0.0;
  double clearance = 0.0;  // footprint to wall when the period began [m]
  double stoppable_fraction = 1.0;
  Input command = Input::Zero();
  PeriodOutcome outcome = PeriodOutcome::kStopped;
  Backup backup = Backup::kNone;
  SafetyAction action = SafetyAction::kStop;
  std::string reason;
  std::string message;
  double speed = 0.0;  // measured |v| [m/s]
};

struct WallRun {
  double min_clearance = std::numeric_limits<double>::infinity();
  std::size_t collisions = 0;
  std::vector<Period> periods;
  SupervisorCounters counters;
  double speed_at_fault = 0.0;

  // The periods after the fault began.
  std::vector<Period> faulted() const {
    std::vector<Period> out;
    for (const Period& p : periods) {
      if (p.t >= kFaultStart) out.push_back(p);
    }
    return out;
  }
};

// Corrupts this period's inputs once the fault is on: (time since the fault began, the input,
// both scans).
using Fault = std::function<void(double, PeriodInput&, perception::LaserScan&, perception::LaserScan&)>;

SupervisorConfig defaultConfig() {
  SupervisorConfig c;
  c.cbmpc.solver.max_solve_time_s = 2.0;  // outcomes, not this machine's timing
  c.timing = TimingMode::kSimulated;
  return c;
}

LatencyInjectionSettings injection(double probability, double scale_s, std::uint32_t seed) {
  LatencyInjectionSettings s;
  s.probability = probability;
  s.scale_s = scale_s;
  s.max_delay_s = std::max(5.0, scale_s);
  s.seed = seed;
  return s;
}

WallRun driveAtWall(const SupervisorConfig& config, const Fault& fault, double seconds = 6.0,
                    std::unique_ptr<OcpSolver> solver = nullptr,
                    const std::function<Wrench(double)>& push = nullptr,
                    const std::function<void(ControlPeriodSupervisor&)>& at_fault = nullptr) {
  sim::World world;
  world.addWall(Point2(0.45 + kWallAhead + 0.05, -3.0), Point2(0.45 + kWallAhead + 0.05, 3.0), 0.1);
  ControlPeriodSupervisor supervisor(config, std::move(solver));
  const FootprintSettings& footprint = config.cbmpc.footprint;
  sim::OmniBase base(sim::OmniBaseSettings(), footprint, sim::WorldPose::Zero(), 0.0);
  sim::LegModel legs;
  legs.enabled = false;
  sim::LidarSim front(sim::frontRightLidar(), 11);
  sim::LidarSim rear(sim::rearLeftLidar(), 12);
  const double T = config.cbmpc.ocp.step_s;
  WallRun run;
  double t = 0.0;
  for (int k = 0; t < seconds; ++k) {
    perception::LaserScan scan_front = front.scan(world, base.pose(), legs, t);
    perception::LaserScan scan_rear = rear.scan(world, base.pose(), legs, t);
    PeriodInput in;
    in.armed = true;
    in.tf_available = true;
    in.lidars[0].mount = front.settings().mount;
    in.lidars[1].mount = rear.settings().mount;
    for (LidarInput& l : in.lidars) {
      l.sequence = static_cast<std::uint64_t>(k) + 1;
      l.age_s = 0.0;
    }
    in.wrench = push ? push(t) : Wrench(40.0, 0.0, 0.0);
    in.wrench_age_s = 0.0;
    in.measured_velocity = base.velocity();
    in.max_stamp_lead_s = 0.0;
    if (t >= kFaultStart) {
      if (run.speed_at_fault == 0.0) {
        run.speed_at_fault = base.velocity().head<2>().norm();
        if (at_fault) at_fault(supervisor);
      }
      fault(t - kFaultStart, in, scan_front, scan_rear);
    }
    in.lidars[0].scan = &scan_front;
    in.lidars[1].scan = &scan_rear;
    const PeriodResult& r = supervisor.runPeriod(in);
    Period p;
    p.t = t;
    p.clearance = world.clearance(base.pose(), footprint);
    p.stoppable_fraction = r.stoppable_fraction;
    p.command = r.command;
    p.outcome = r.outcome;
    p.backup = r.backup;
    p.action = r.decision.action;
    p.reason = r.decision.reason;
    p.message = r.message;
    p.speed = base.velocity().head<2>().norm();
    run.periods.push_back(p);
    EXPECT_TRUE(r.command.allFinite());
    for (int d = 0; d < 3; ++d) {
      EXPECT_LE(std::abs(r.command[d]), config.cbmpc.ocp.input_limit[d]);
    }
    for (int j = 0; j < 4; ++j) {
      base.step(world, r.command, T / 4);
      run.min_clearance = std::min(run.min_clearance, world.clearance(base.pose(), footprint));
    }
    t += T;
  }
  run.collisions = base.collisions().size();
  run.counters = supervisor.counters();
  return run;
}

bool anyReasonContains(const std::vector<Period>& periods, const std::string& text) {
  return std::any_of(periods.begin(), periods.end(), [&](const Period& p) {
    return p.reason.find(text) != std::string::npos || p.message.find(text) != std::string::npos;
  });
}

void expectNoContact(const WallRun& run) {
  EXPECT_EQ(run.collisions, 0u);
  EXPECT_GT(run.min_clearance, 0.0);
}

void expectStandsStill(const WallRun& run) {
  ASSERT_FALSE(run.periods.empty());
  EXPECT_LT(run.periods.back().speed, 1e-3);
  EXPECT_TRUE(run.periods.back().command.isZero(1e-9));
}

void fillRanges(perception::LaserScan& s, float value) {
  std::fill(s.ranges.begin(), s.ranges.end(), value);
}

TEST(SupervisorAtWall, WithoutFaultTheCbfsHoldTheWalkerOffTheWall) {
  const WallRun run = driveAtWall(defaultConfig(), [](double, PeriodInput&, perception::LaserScan&,
                                                      perception::LaserScan&) {});
  expectNoContact(run);
  EXPECT_GT(run.speed_at_fault, 0.2);  // the faults below hit a walker that is rolling
  // It did approach: the wall held it, not a brake.
  EXPECT_LT(run.min_clearance, 0.2);
  EXPECT_EQ(run.counters.obstacle_aware_brakes, 0u);
}

struct ScanFault {
  const char* name;
  float value;
  const char* reason;
};

class ScanLies : public ::testing::TestWithParam<ScanFault> {};

TEST_P(ScanLies, BothLidarsLyingAboutFreeSpaceBrakeBeforeTheWall) {
  const ScanFault f = GetParam();
  const WallRun run = driveAtWall(defaultConfig(), [&](double, PeriodInput&,
                                                       perception::LaserScan& a,
                                                       perception::LaserScan& b) {
    fillRanges(a, f.value);
    fillRanges(b, f.value);
  });
  expectNoContact(run);
  expectStandsStill(run);
  const auto after = run.faulted();
  EXPECT_TRUE(std::all_of(after.begin(), after.end(),
                          [](const Period& p) { return p.action == SafetyAction::kBrake; }));
  EXPECT_TRUE(anyReasonContains(after, f.reason)) << after.front().reason;
}

INSTANTIATE_TEST_SUITE_P(
    Faults, ScanLies,
    ::testing::Values(ScanFault{"zeros", 0.0f, "blind (0 % valid beams)"},
                      ScanFault{"negative", -1.0f, "blind (0 % valid beams)"},
                      ScanFault{"beyond_max", 1e6f, "blind (0 % valid beams)"},
                      ScanFault{"nan", std::numeric_limits<float>::quiet_NaN(), "blind"}),
    [](const ::testing::TestParamInfo<ScanFault>& info) { return std::string(info.param.name); });

TEST(SupervisorAtWall, ScansFromTheWrongFrameAreRejectedCountedOnceAndBrake) {
  const WallRun run = driveAtWall(defaultConfig(), [](double, PeriodInput& in,
                                                      perception::LaserScan&,
                                                      perception::LaserScan&) {
    for (LidarInput& l : in.lidars) l.rejection = "frame 'laser_spoof' is not the mount's";
  });
  expectNoContact(run);
  expectStandsStill(run);
  EXPECT_TRUE(anyReasonContains(run.faulted(), "rejected (frame 'laser_spoof'"));
  // One rejection per scan (one scan per period here), not more.
  const auto faulted = static_cast<std::uint64_t>(run.faulted().size());
  EXPECT_EQ(run.counters.scans_rejected[0], faulted);
  EXPECT_EQ(run.counters.scans_rejected[1], faulted);
}

TEST(SupervisorAtWall, ScansOverTheBeamCapAreRejectedWithTheReason) {
  SupervisorConfig config = defaultConfig();
  config.fusion.max_beams = 1000;
  const WallRun run = driveAtWall(config, [](double, PeriodInput&, perception::LaserScan& a,
                                             perception::LaserScan& b) {
    for (perception::LaserScan* s : {&a, &b}) {
      s->ranges.resize(4000, 5.0f);
      s->angle_increment = (s->angle_max - s->angle_min) / 3999.0;
    }
  });
  expectNoContact(run);
  expectStandsStill(run);
  EXPECT_TRUE(anyReasonContains(run.faulted(), "rejected ("));
}

TEST(SupervisorAtWall, StaleScansBrake) {
  const WallRun run = driveAtWall(defaultConfig(), [](double since, PeriodInput& in,
                                                      perception::LaserScan&,
                                                      perception::LaserScan&) {
    for (LidarInput& l : in.lidars) l.age_s = 0.2 + since;
  });
  expectNoContact(run);
  expectStandsStill(run);
  EXPECT_TRUE(anyReasonContains(run.faulted(), "stale"));
}

TEST(SupervisorAtWall, StampFromTheFutureBrakes) {
  const WallRun run = driveAtWall(defaultConfig(), [](double, PeriodInput& in,
                                                      perception::LaserScan&,
                                                      perception::LaserScan&) {
    in.max_stamp_lead_s = 10.0;  // odometry stamped 10 s ahead
  });
  expectNoContact(run);
  expectStandsStill(run);
  EXPECT_TRUE(anyReasonContains(run.faulted(), "in the future"));
}

TEST(SupervisorAtWall, ASecondPublisherBrakes) {
  const WallRun run = driveAtWall(defaultConfig(), [](double, PeriodInput& in,
                                                      perception::LaserScan&,
                                                      perception::LaserScan&) {
    in.input_origin_fault = "scan_front_right published by /driver and /intruder";
  });
  expectNoContact(run);
  expectStandsStill(run);
  EXPECT_TRUE(anyReasonContains(run.faulted(), "/driver and /intruder"));
}

TEST(SupervisorAtWall, ImplausibleOrNonFiniteWrenchBrakes) {
  for (const Wrench& w : {Wrench(2000.0, 0.0, 0.0),
                         Wrench(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0)}) {
    const WallRun run = driveAtWall(defaultConfig(), [&](double, PeriodInput& in,
                                                         perception::LaserScan&,
                                                         perception::LaserScan&) {
      in.wrench = w;
    });
    expectNoContact(run);
    expectStandsStill(run);
    EXPECT_TRUE(anyReasonContains(run.faulted(), "implausible"));
  }
}

TEST(SupervisorAtWall, OneLidarBlindDegradesAndStillKeepsOffTheWall) {
  const WallRun run = driveAtWall(defaultConfig(), [](double, PeriodInput&,
                                                      perception::LaserScan& front,
                                                      perception::LaserScan&) {
    fillRanges(front, 0.0f);
  });
  expectNoContact(run);
  const auto after = run.faulted();
  EXPECT_TRUE(std::all_of(after.begin(), after.end(),
                          [](const Period& p) { return p.action == SafetyAction::kDegrade; }));
  EXPECT_TRUE(anyReasonContains(after, "front-right scan blind"));
}

using testing_support::FailingWhileFlagged;

TEST(SupervisorAtWall, SolverFailureBrakesAwareOfTheWall) {
  const SupervisorConfig config = defaultConfig();
  bool fail = false;
  const WallRun run = driveAtWall(
      config,
      [&](double, PeriodInput&, perception::LaserScan&, perception::LaserScan&) { fail = true; },
      6.0, std::make_unique<FailingWhileFlagged>(config.cbmpc, &fail));
  expectNoContact(run);
  expectStandsStill(run);
  const auto after = run.faulted();
  // The first faulted period solves before the flag is read; every later one fails.
  EXPECT_TRUE(std::all_of(after.begin() + 1, after.end(), [](const Period& p) {
    return p.outcome == PeriodOutcome::kControllerFallback &&
           p.backup == Backup::kObstacleAwareBrake;
  }));
  EXPECT_TRUE(anyReasonContains(after, "injected failure"));
}

TEST(SupervisorAtWall, EverySolveLateFollowsTheShiftedPlanBrieflyThenBrakes) {
  // From the fault on, every solve takes >= 1 s (injected): none is ever in time. A gentle push
  // (6 N, 0.3 m/s), so that at the fault the wall is still far and the plan's rows are not
  // binding: its
  // shifted tail passes the exact check from where the walker really is. (Pressed against the
  // wall, the base's own lag moves the walker off the plan's prediction by more than the check's
  // 1e-6 tolerance and the brake takes over at once; the test below covers that case.)
  const SupervisorConfig config = defaultConfig();
  const WallRun run = driveAtWall(
      config, [](double, PeriodInput&, perception::LaserScan&, perception::LaserScan&) {}, 6.0,
      nullptr, [](double) { return Wrench(6.0, 0.0, 0.0); }, [](ControlPeriodSupervisor& s) { s.setLatencyInjection(injection(1.0, 1.0, 3)); });
  expectNoContact(run);
  expectStandsStill(run);
  const auto after = run.faulted();
  const int max_shifted = config.supervisor.max_shifted_plan_periods;
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].outcome, PeriodOutcome::kDeadlineMissed);
    if (static_cast<int>(i) >= max_shifted) {
      EXPECT_EQ(after[i].backup, Backup::kObstacleAwareBrake);
    }
  }
  EXPECT_GT(run.counters.shifted_plan_periods, 0u);  // the plan in hand was still safe
  EXPECT_LE(run.counters.shifted_plan_periods, static_cast<std::uint64_t>(max_shifted));
  EXPECT_TRUE(anyReasonContains(after, "injected solve latency ran past the deadline"));
}

TEST(SupervisorAtWall, HeavyTailedSolveLatencyNeverTouchesTheWall) {
  // A third of the solves delayed, Pareto from 20 ms (shape 1.2): about 1 in 18 past the 80 ms
  // deadline, some by seconds.
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const WallRun run = driveAtWall(
        defaultConfig(), [](double, PeriodInput&, perception::LaserScan&, perception::LaserScan&) {},
        6.0, nullptr, nullptr,
        [seed](ControlPeriodSupervisor& s) { s.setLatencyInjection(injection(0.3, 0.02, seed)); });
    expectNoContact(run);
    EXPECT_GT(run.counters.deadline_misses, 0u) << "seed " << seed;
  }
}

TEST(SupervisorAtWall, TheWalkerStopsWhenTheUserLetsGoWhateverTheSolverDoes) {
  // The user pushes for 1 s and lets go; from then on every solve is late by seconds. The
  // shifted plan of the push stands in for at most max_shifted_plan_periods, then the walker
  // brakes to a stop, in free space too.
  const SupervisorConfig config = defaultConfig();
  const auto push = [](double t) { return t < kFaultStart ? Wrench(40.0, 0.0, 0.0) : Wrench::Zero(); };
  const WallRun run = driveAtWall(
      config, [](double, PeriodInput&, perception::LaserScan&, perception::LaserScan&) {}, 4.0,
      nullptr, push,
      [](ControlPeriodSupervisor& s) { s.setLatencyInjection(injection(1.0, 2.0, 9)); });
  EXPECT_GT(run.speed_at_fault, 0.2);
  expectNoContact(run);
  // Stopped within the shifted periods plus the stop from the approach speed at 1 m/s^2 (and
  // the jerk ramp): well inside 2 s.
  for (const Period& p : run.periods) {
    if (p.t >= kFaultStart + 2.0) {
      EXPECT_LT(p.speed, 1e-3) << "t " << p.t;
    }
  }
}

TEST(SupervisorAtWall, APlanNoBaseCanFollowIsCutToAStoppableCommand) {
  // cbf_rate at the safe envelope's top, 1 / T: the rows then let a plan run at the wall until
  // one step before its margin and stop at once, as the OCP's model can and no base can.
  // Pushed at 100 N, every command handed out must still be one the base can stop from (held
  // for a period, then 1 m/s^2) before the wall's margin; the stopping guard cuts the rest,
  // and the walker never touches.
  SupervisorConfig config = defaultConfig();
  const double T = config.cbmpc.ocp.step_s;
  config.cbmpc.ocp.cbf_rate = 1.0 / T;
  const double a = config.cbmpc.braking.deceleration.x();
  const WallRun run = driveAtWall(
      config, [](double, PeriodInput&, perception::LaserScan&, perception::LaserScan&) {}, 5.0,
      nullptr, [](double) { return Wrench(100.0, 0.0, 0.0); });
  expectNoContact(run);
  EXPECT_GT(run.counters.stopping_guard_periods, 0u);
  bool cut = false;
  double peak = 0.0;
  for (const Period& p : run.periods) {
    const double v = std::max(0.0, p.command.x());
    peak = std::max(peak, v);
    double travel = v * T;
    for (int k = 1; v - k * T * a > 0.0; ++k) travel += (v - k * T * a) * T;
    // LiDAR noise (sim/lidar_sim.h: 1 cm sd; the wall's points are its nearest returns).
    EXPECT_LE(travel, p.clearance - config.cbmpc.ocp.safety_margin + 0.03) << "t " << p.t;
    cut = cut || p.stoppable_fraction < 1.0;
  }
  EXPECT_TRUE(cut);
  EXPECT_GT(peak, 0.5);  // it did move: the guard slows, it does not freeze
}

}  // namespace
