#include "iwander_cbmpc/core/solver/hildreth_qp.h"

#include <algorithm>
#include <cmath>

namespace iwander_cbmpc {

void hildrethQp(const Eigen::MatrixXd& a, Eigen::Index rows, const std::vector<double>& values,
                const Eigen::VectorXd& norms, int sweeps, double tol,
                Eigen::VectorXd& multipliers, Eigen::VectorXd& d) {
  multipliers.head(rows).setZero();
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    double largest = 0.0;
    for (Eigen::Index c = 0; c < rows; ++c) {
      if (!(norms[c] > 1e-12)) continue;
      const double residual = values[static_cast<std::size_t>(c)] + a.col(c).dot(d);
      const double updated = std::max(0.0, multipliers[c] - residual / norms[c]);
      const double change = updated - multipliers[c];
      if (change != 0.0) {
        d += change * a.col(c);
        multipliers[c] = updated;
        largest = std::max(largest, std::abs(change) * norms[c]);
      }
    }
    if (largest < tol) break;
  }
}

}  // namespace iwander_cbmpc
