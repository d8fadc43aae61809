// A test hook: a seeded, heavy-tailed delay added to the CB-MPC's solves, so that a deadline
// miss is a reproducible event instead of whatever a loaded machine happens to do. With
// probability `probability` a solve is delayed by a Pareto-distributed time (scale x_m, shape
// alpha: P(delay > t) = (x_m / t)^alpha for t >= x_m), capped at max_delay_s; otherwise by 0.
// A solve then misses a deadline D >= x_m with probability p (x_m / D)^alpha: with the campaign's
// p = 0.3, x_m = 20 ms, alpha = 1.2 and the default 80 ms deadline, 1 solve in 18; the tail
// reaches the seconds that CPU starvation produced on the 2-core VM (solves of 1.5-3.7 s under
// busy loops on both cores).
// Under TimingMode::kSimulated the delay is added to the solve's time without waiting (the run
// stays deterministic and fast); under kSteady the supervisor sleeps it, up to the deadline.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "iwander_cbmpc/core/settings.h"
#include "iwander_cbmpc/core/settings_fields.h"

namespace iwander_cbmpc {
namespace supervisor {

struct LatencyInjectionSettings {
  double probability = 0.0;   ///< of a delayed solve; 0 turns the hook off [-]
  double scale_s = 0.02;      ///< Pareto x_m [s]
  double shape = 1.2;         ///< Pareto alpha [-]
  double max_delay_s = 5.0;   ///< cap [s]
  std::uint32_t seed = 1;

  bool enabled() const { return probability > 0.0; }
  /// The ranges of latencyInjectionSettingsFields() (keys "test_hooks.solve_latency.<member>")
  /// and max_delay_s >= scale_s.
  std::vector<SettingsViolation> validate() const;
};

/// The field table of LatencyInjectionSettings (core/settings_fields.h), keys as the node's
/// test_hooks/solve_latency/* parameters without the prefix.
const std::vector<SettingsField<LatencyInjectionSettings>>& latencyInjectionSettingsFields();

class SolveLatencyInjection {
 public:
  /// `settings` must pass validate(); throws std::invalid_argument otherwise.
  explicit SolveLatencyInjection(const LatencyInjectionSettings& settings);
  /// The delay of the next solve [s]; the same seed gives the same sequence on every platform
  /// (the draws use the generator's bits directly, not a library distribution).
  double nextDelay();

 private:
  double uniform();  ///< in (0, 1)

  LatencyInjectionSettings settings_;
  std::mt19937 generator_;
};

}  // namespace supervisor
}  // namespace iwander_cbmpc
