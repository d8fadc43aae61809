// The one percentile definition of the package: diagnostics, the protocol, the campaign, the
// tools and the benchmarks all report with it, so a p99 in /diagnostics is the p99 of the
// protocol and of the solver benchmark's scorer (shared/bench/score.py).
//
// Definition (numpy's method="higher"): the ascending sorted sample at index ceil((n - 1) q),
// q in [0, 1]. q = 0 is the minimum, q = 1 the maximum, and the result is always one of the
// values (no interpolation: a reported solve time was measured). With n = 200, p99 is the
// 199th smallest value (index 198).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace iwander_cbmpc {

/// The q-quantile of `values` as defined above; NaN when `values` is empty or q is NaN; q is
/// clamped to [0, 1]. Takes a copy because it sorts (nth_element).
inline double percentile(std::vector<double> values, double q) {
  if (values.empty() || std::isnan(q)) return std::numeric_limits<double>::quiet_NaN();
  q = std::clamp(q, 0.0, 1.0);
  const double last = static_cast<double>(values.size() - 1);
  // The 1e-9 absorbs the representation error of q (0.29 * 100 is 28.999999999999996).
  const auto index = static_cast<std::size_t>(std::min(last, std::ceil(last * q - 1e-9)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index),
                   values.end());
  return values[index];
}

}  // namespace iwander_cbmpc
