// What the console says about the walker: one line when its state changes, with the reason,
// and a reminder at most every repeat_s while a state other than normal lasts. /diagnostics
// says the same once a second for tools; a person at the console needs to see the change
// itself (the walker braked, why, and when it recovered) without watching a topic.
//
// The state is the safety action (core/input_watchdog.h), the period's outcome class (planning,
// admittance, braking, fallback, deadline missed with its backup, not armed) and the reason
// with its numbers left out: "scan of lidar_front_right stale (0.13 s)" and "(0.14 s)" are one
// state, a stale scan and a stale wrench are two. The line of a change carries the reason with
// its numbers; the line of a return to normal says what it ended and how long it lasted.
// ROS-free: the node maps Severity onto ROS_INFO / ROS_WARN / ROS_ERROR.
#pragma once

#include <string>

#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

namespace iwander_cbmpc {
namespace supervisor {

struct StatusLine {
  enum class Severity { kInfo, kWarn, kError };
  Severity severity = Severity::kInfo;
  std::string text;
};

class StatusNarrator {
 public:
  /// repeat_s > 0: the least time between two reminders of one lasting state [s]; throws
  /// std::invalid_argument otherwise.
  explicit StatusNarrator(double repeat_s = 5.0);

  /// The period's result at time now_s (any monotonic clock) [s]. Returns true and fills `line`
  /// when the console should say something now: a change of state, or a reminder.
  bool update(const PeriodResult& period, double now_s, StatusLine& line);

 private:
  struct State {
    SafetyAction action = SafetyAction::kStop;
    std::string outcome;  ///< the outcome class, with its backup
    std::string reason;   ///< without its numbers
    bool normal = false;
  };
  static State classify(const PeriodResult& period, std::string& detail);

  double repeat_s_;
  bool started_ = false;
  State state_;
  std::string detail_;       ///< the lasting state's reason as first reported, with numbers
  double since_s_ = 0.0;     ///< when the lasting state began
  double reminded_s_ = 0.0;  ///< when it was last reported
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
