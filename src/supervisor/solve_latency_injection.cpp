#include "iwander_cbmpc/supervisor/solve_latency_injection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iwander_cbmpc {
namespace supervisor {

std::vector<SettingsViolation> LatencyInjectionSettings::validate() const {
  std::vector<SettingsViolation> v;
  if (!(probability >= 0.0 && probability <= 1.0)) {
    v.push_back({"test_hooks.solve_latency.probability", "must be in [0, 1]"});
  }
  if (!(scale_s > 0.0 && std::isfinite(scale_s))) {
    v.push_back({"test_hooks.solve_latency.scale_s", "must be finite and > 0 [s]"});
  }
  if (!(shape > 0.0 && std::isfinite(shape))) {
    v.push_back({"test_hooks.solve_latency.shape", "must be finite and > 0"});
  }
  if (!(max_delay_s >= scale_s && std::isfinite(max_delay_s))) {
    v.push_back({"test_hooks.solve_latency.max_delay_s", "must be finite and >= scale_s [s]"});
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
