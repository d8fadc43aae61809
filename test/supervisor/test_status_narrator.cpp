// The console's account of the walker (supervisor/status_narrator.h): once at each change, with
// the reason; reminders while a state other than normal lasts; nothing while all is normal.
#include "iwander_cbmpc/supervisor/status_narrator.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace {

using iwander_cbmpc::SafetyAction;
using iwander_cbmpc::supervisor::Backup;
using iwander_cbmpc::supervisor::PeriodOutcome;
using iwander_cbmpc::supervisor::PeriodResult;
using iwander_cbmpc::supervisor::StatusLine;
using iwander_cbmpc::supervisor::StatusNarrator;

PeriodResult period(SafetyAction action, PeriodOutcome outcome, const std::string& reason = "",
                    const std::string& message = "") {
  PeriodResult r;
  r.decision.action = action;
  r.decision.reason = reason;
  r.outcome = outcome;
  r.message = message;
  return r;
}

// Feeds `count` periods of 0.1 s from *t on and returns the lines said.
std::vector<StatusLine> run(StatusNarrator& narrator, const PeriodResult& p, int count, double* t) {
  std::vector<StatusLine> said;
  for (int k = 0; k < count; ++k) {
    StatusLine line;
    if (narrator.update(p, *t, line)) said.push_back(line);
    *t += 0.1;
  }
  return said;
}

TEST(StatusNarrator, SaysEachChangeOnceWithItsReasonAndRemindsWhileItLasts) {
  StatusNarrator narrator(5.0);
  double t = 100.0;
  const PeriodResult planning = period(SafetyAction::kNormal, PeriodOutcome::kSolved);
  // The first period says what the walker does; then nothing while it stays normal.
  std::vector<StatusLine> said = run(narrator, planning, 50, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kInfo);
  EXPECT_EQ(said[0].text, "normal: planning");

  // 12 s of braking on a stale scan whose age grows every period: one line at the change with
  // the reason, then a reminder every 5 s (at 5 and 10 s), not one per period.
  said.clear();
  for (int k = 0; k < 120; ++k) {
    const std::string reason =
        "scan of lidar_front_right stale (" + std::to_string(0.13 + 0.1 * k) + " s > 0.125 s)";
    StatusLine line;
    if (narrator.update(period(SafetyAction::kBrake, PeriodOutcome::kBraked, reason), t, line)) {
      said.push_back(line);
    }
    t += 0.1;
  }
  ASSERT_EQ(said.size(), 3u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kError);
  EXPECT_EQ(said[0].text.rfind("brake: braking (scan of lidar_front_right stale (0.13", 0), 0u)
      << said[0].text;
  EXPECT_NE(said[0].text.find("after 5.0 s of normal: planning"), std::string::npos)
      << said[0].text;
  EXPECT_EQ(said[1].text.rfind("still brake: braking (scan of lidar_front_right stale", 0), 0u)
      << said[1].text;
  EXPECT_NE(said[1].text.find("for 5.0 s"), std::string::npos) << said[1].text;
  EXPECT_NE(said[2].text.find("for 10.0 s"), std::string::npos) << said[2].text;

  // Back to planning: one line that says what ended and how long it lasted.
  said = run(narrator, planning, 30, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kInfo);
  EXPECT_EQ(said[0].text.rfind("recovered: planning again, after 12.0 s of brake: braking", 0), 0u)
      << said[0].text;
}

TEST(StatusNarrator, AnotherReasonOrOutcomeIsAnotherState) {
  StatusNarrator narrator(5.0);
  double t = 0.0;
  run(narrator, period(SafetyAction::kNormal, PeriodOutcome::kSolved), 3, &t);
  // The same action for another reason is a change.
  const auto scan = period(SafetyAction::kBrake, PeriodOutcome::kBraked, "scan stale (0.2 s)");
  const auto wrench = period(SafetyAction::kBrake, PeriodOutcome::kBraked, "wrench stale (0.3 s)");
  EXPECT_EQ(run(narrator, scan, 3, &t).size(), 1u);
  EXPECT_EQ(run(narrator, wrench, 3, &t).size(), 1u);
  // A CB-MPC fallback names the solver's reason (the period's message), and a change of it is
  // said; a deadline miss names its backup and is a warning, not an error.
  const auto failed = period(SafetyAction::kNormal, PeriodOutcome::kControllerFallback, "",
                             "solver: working set did not settle");
  std::vector<StatusLine> said = run(narrator, failed, 3, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kError);
  EXPECT_EQ(said[0].text.rfind("normal: CB-MPC fallback, braking (solver: working set did not "
                               "settle), after 0.3 s of brake: braking",
                               0),
            0u)
      << said[0].text;
  PeriodResult late = period(SafetyAction::kNormal, PeriodOutcome::kDeadlineMissed, "",
                             "work 83.1 ms > 80 ms");
  late.backup = Backup::kShiftedPlan;
  said = run(narrator, late, 3, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kWarn);
  EXPECT_EQ(said[0].text.rfind("normal: deadline missed, shifted plan (work 83.1 ms > 80 ms)", 0),
            0u)
      << said[0].text;
  // Degraded sensing is a warning; not armed is an error that is repeated while it lasts.
  said = run(narrator, period(SafetyAction::kDegrade, PeriodOutcome::kSolved, "lidar lost"), 3, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kWarn);
  said = run(narrator,
             period(SafetyAction::kStop, PeriodOutcome::kStopped, "not armed: bad parameter"), 101,
             &t);
  ASSERT_EQ(said.size(), 3u);  // at once, after 5 s and after 10 s
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kError);
  EXPECT_EQ(said[0].text.rfind("stop: stopped (not armed: bad parameter)", 0), 0u) << said[0].text;
  // Slack is not normal either.
  said = run(narrator, period(SafetyAction::kNormal, PeriodOutcome::kSolvedWithSlack), 3, &t);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].severity, StatusLine::Severity::kWarn);
}

TEST(StatusNarrator, NumbersInTheReasonDoNotMakeANewState) {
  StatusNarrator narrator(5.0);
  double t = 0.0;
  const std::vector<std::string> reasons = {"clock lead 1.5e-02 s > 0.05 s",
                                            "clock lead 2.25e-02 s > 0.05 s",
                                            "clock lead -3 s > 0.05 s", "clock lead 7 s > 0.05 s"};
  int said = 0;
  for (const std::string& reason : reasons) {
    StatusLine line;
    said += narrator.update(period(SafetyAction::kBrake, PeriodOutcome::kBraked, reason), t, line);
    t += 0.1;
  }
  EXPECT_EQ(said, 1);
}

TEST(StatusNarrator, RejectsANonPositiveRepeat) {
  EXPECT_THROW(StatusNarrator(0.0), std::invalid_argument);
  EXPECT_THROW(StatusNarrator(-1.0), std::invalid_argument);
}

}  // namespace
