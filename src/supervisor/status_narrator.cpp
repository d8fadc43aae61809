#include "iwander_cbmpc/supervisor/status_narrator.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace iwander_cbmpc {
namespace supervisor {
namespace {

bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// The reason with each number replaced by '#': the state it names, not its figures.
std::string withoutNumbers(const std::string& text) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    const bool signed_number =
        (c == '-' || c == '+' || c == '.') && i + 1 < text.size() && isDigit(text[i + 1]);
    if (!isDigit(c) && !signed_number) {
      out += c;
      ++i;
      continue;
    }
    out += '#';
    ++i;
    while (i < text.size()) {
      const char d = text[i];
      const bool exponent = (d == 'e' || d == 'E') && i + 1 < text.size() &&
                            (isDigit(text[i + 1]) || text[i + 1] == '-' || text[i + 1] == '+');
      const bool exponent_sign = (d == '-' || d == '+') && (text[i - 1] == 'e' || text[i - 1] == 'E');
      if (!(isDigit(d) || d == '.' || exponent || exponent_sign)) break;
      ++i;
    }
  }
  return out;
}

std::string seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f s", s);
  return buffer;
}

}  // namespace

StatusNarrator::StatusNarrator(double repeat_s) : repeat_s_(repeat_s) {
  if (!(repeat_s > 0.0) || !std::isfinite(repeat_s)) {
    throw std::invalid_argument("StatusNarrator: repeat_s must be finite and > 0");
  }
}

StatusNarrator::State StatusNarrator::classify(const PeriodResult& period, std::string& detail) {
  State s;
  s.action = period.decision.action;
  detail = period.decision.reason;
  switch (period.outcome) {
    case PeriodOutcome::kStopped: s.outcome = "stopped"; break;
    case PeriodOutcome::kBraked: s.outcome = "braking"; break;
    case PeriodOutcome::kSolved: s.outcome = "planning"; break;
    case PeriodOutcome::kSolvedWithSlack: s.outcome = "planning with slack"; break;
    case PeriodOutcome::kAdmittance: s.outcome = "admittance control"; break;
    case PeriodOutcome::kControllerFallback:
      s.outcome = "CB-MPC fallback, braking";
      detail = period.message;
      break;
    case PeriodOutcome::kDeadlineMissed:
      s.outcome = std::string("deadline missed, ") + toString(period.backup);
      detail = period.message;
      break;
  }
  s.reason = withoutNumbers(detail);
  s.normal = s.action == SafetyAction::kNormal && (period.outcome == PeriodOutcome::kSolved ||
                                                   period.outcome == PeriodOutcome::kAdmittance);
  return s;
}

bool StatusNarrator::update(const PeriodResult& period, double now_s, StatusLine& line) {
  std::string detail;
  const State s = classify(period, detail);
  const auto describe = [](const State& state, const std::string& why) {
    std::string text = std::string(toString(state.action)) + ": " + state.outcome;
    if (!why.empty()) text += " (" + why + ")";
    return text;
  };
  const bool stops = s.action == SafetyAction::kBrake || s.action == SafetyAction::kStop ||
                     period.outcome == PeriodOutcome::kStopped ||
                     period.outcome == PeriodOutcome::kBraked ||
                     period.outcome == PeriodOutcome::kControllerFallback;
  if (s.normal) {
    line.severity = StatusLine::Severity::kInfo;
  } else if (stops) {
    line.severity = StatusLine::Severity::kError;  // braking, stopped, not armed
  } else {
    line.severity = StatusLine::Severity::kWarn;  // degraded sensing, slack, a late period
  }
  const bool changed = !started_ || s.action != state_.action || s.outcome != state_.outcome ||
                       s.reason != state_.reason;
  if (changed) {
    if (s.normal && started_ && !state_.normal) {
      line.text = "recovered: " + s.outcome + " again, after " + seconds(now_s - since_s_) +
                  " of " + describe(state_, detail_);
    } else {
      line.text = describe(s, detail);
      if (started_) line.text += ", after " + seconds(now_s - since_s_) + " of " +
                                 std::string(toString(state_.action)) + ": " + state_.outcome;
    }
    state_ = s;
    detail_ = detail;
    since_s_ = now_s;
    reminded_s_ = now_s;
    started_ = true;
    return true;
  }
  // A microsecond of slack: periods summed in floating point land just short of the repeat.
  if (!s.normal && now_s - reminded_s_ >= repeat_s_ - 1e-6) {
    reminded_s_ = now_s;
    line.text = "still " + describe(s, detail) + ", for " + seconds(now_s - since_s_);
    return true;
  }
  return false;
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
