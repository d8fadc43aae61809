#include "iwander_cbmpc/supervisor/solve_latency_injection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iwander_cbmpc {
namespace supervisor {

const std::vector<SettingsField<LatencyInjectionSettings>>& latencyInjectionSettingsFields() {
  using S = LatencyInjectionSettings;
  static const std::vector<SettingsField<S>> table = {
      {realField("probability", 1, "", 0.0, false, 1.0, false, "-", "test hook",
                 "of a delayed solve; 0 turns the hook off"),
       IWANDER_FIELD_SCALAR(S, probability)},
      {positiveField("scale_s", 1, "s", "x_m", "test hook", "Pareto scale of the delays"),
       IWANDER_FIELD_SCALAR(S, scale_s)},
      {positiveField("shape", 1, "", "alpha", "test hook", "Pareto shape of the delays"),
       IWANDER_FIELD_SCALAR(S, shape)},
      {positiveField("max_delay_s", 1, "s", "-", "test hook", "cap of a delay (>= scale_s)"),
       IWANDER_FIELD_SCALAR(S, max_delay_s)},
      {{"seed", FieldType::kInteger, 1, "", 0.0, 4294967295.0, false, false, {}, "-", "test hook",
        "of the delays' generator (32-bit unsigned)"},
       IWANDER_FIELD_SCALAR(S, seed)},
  };
  return table;
}

std::vector<SettingsViolation> LatencyInjectionSettings::validate() const {
  std::vector<SettingsViolation> v;
  checkFields(latencyInjectionSettingsFields(), *this, v);
  for (auto& x : v) x.key = "test_hooks.solve_latency." + x.key;
  if (v.empty() && !(max_delay_s >= scale_s)) {
    v.push_back({"test_hooks.solve_latency.max_delay_s", "must be >= scale_s [s]"});
  }
  return v;
}

SolveLatencyInjection::SolveLatencyInjection(const LatencyInjectionSettings& settings)
    : settings_(settings), generator_(settings.seed) {
  const auto violations = settings_.validate();
  if (!violations.empty()) {
    throw std::invalid_argument("invalid latency injection: " + describe(violations));
  }
}

double SolveLatencyInjection::uniform() {
  return (static_cast<double>(generator_()) + 0.5) / 4294967296.0;
}

double SolveLatencyInjection::nextDelay() {
  // Two draws per solve whether it is delayed or not: the sequence of delayed solves does not
  // shift when the probability changes.
  const double pick = uniform();
  const double tail = uniform();
  if (!(pick < settings_.probability)) return 0.0;
  return std::min(settings_.scale_s * std::pow(tail, -1.0 / settings_.shape),
                  settings_.max_delay_s);
}

}  // namespace supervisor
}  // namespace iwander_cbmpc
