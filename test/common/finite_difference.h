// Shared test helpers: central finite differences and Eigen vector comparisons.
//
// Every analytic derivative in the core is checked against these, so a sign slip in the paper
// (or in the code) shows up as a failed comparison rather than a slowly converging solver.
// The central difference has truncation error O(h^2 f''') and rounding error O(eps |f| / h);
// h = 1e-6 balances the two for the O(1)..O(1e3) magnitudes of our costs and rows.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

constexpr double kFiniteDifferenceStep = 1e-6;

/// Central finite-difference gradient of a scalar function of an Eigen vector.
template <typename Function>
Eigen::VectorXd centralDifferenceGradient(const Function& f, const Eigen::VectorXd& x,
                                          double h = kFiniteDifferenceStep) {
  Eigen::VectorXd grad(x.size());
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    probe[i] = x[i] + h;
    const double up = f(probe);
    probe[i] = x[i] - h;
    const double down = f(probe);
    probe[i] = x[i];
    grad[i] = (up - down) / (2.0 * h);
  }
  return grad;
}

/// Central finite-difference gradient of a scalar function of an input sequence
/// (std::vector<Eigen::Vector3d>, one entry per horizon step): one 3-vector per step.
template <typename Function>
std::vector<Eigen::Vector3d> centralDifferenceGradient(const Function& f,
                                                       const std::vector<Eigen::Vector3d>& u,
                                                       double h = kFiniteDifferenceStep) {
  std::vector<Eigen::Vector3d> grad(u.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> probe = u;
  for (std::size_t k = 0; k < u.size(); ++k) {
    for (int d = 0; d < 3; ++d) {
      probe[k][d] = u[k][d] + h;
      const double up = f(probe);
      probe[k][d] = u[k][d] - h;
      const double down = f(probe);
      probe[k][d] = u[k][d];
      grad[k][d] = (up - down) / (2.0 * h);
    }
  }
  return grad;
}

/// Stacks a sequence of 3-vectors into one vector, so sequences compare with EXPECT_VEC_NEAR.
inline Eigen::VectorXd flatten(const std::vector<Eigen::Vector3d>& sequence) {
  Eigen::VectorXd out(3 * static_cast<Eigen::Index>(sequence.size()));
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    out.segment<3>(3 * static_cast<Eigen::Index>(k)) = sequence[k];
  }
  return out;
}

inline Eigen::VectorXd flatten(const std::vector<double>& values) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) out[static_cast<Eigen::Index>(i)] = values[i];
  return out;
}

/// gtest predicate-formatter: every entry of `actual` within `tol` of `expected`. A NaN entry
/// always fails (|NaN - x| <= tol is false), and so does a size mismatch.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult vectorsNear(const char* actual_expr, const char* expected_expr,
                                       const char* tol_expr,
                                       const Eigen::MatrixBase<DerivedA>& actual,
                                       const Eigen::MatrixBase<DerivedB>& expected, double tol) {
  if (actual.size() != expected.size()) {
    return ::testing::AssertionFailure()
           << actual_expr << " has " << actual.size() << " entries but " << expected_expr
           << " has " << expected.size();
  }
  std::ostringstream bad;
  bool ok = true;
  for (Eigen::Index i = 0; i < actual.size(); ++i) {
    const double a = actual.derived().coeff(i);
    const double e = expected.derived().coeff(i);
    if (!(std::abs(a - e) <= tol)) {
      ok = false;
      bad << "\n  [" << i << "] " << a << " vs " << e << " (diff " << a - e << ")";
    }
  }
  if (ok) return ::testing::AssertionSuccess();
  Eigen::IOFormat row(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", ", ", "", "", "(", ")");
  return ::testing::AssertionFailure()
         << actual_expr << " and " << expected_expr << " differ by more than " << tol_expr
         << " (= " << tol << ")\n  actual:   " << actual.transpose().format(row)
         << "\n  expected: " << expected.transpose().format(row) << bad.str();
}

/// EXPECT_VEC_NEAR(a, b, tol): Eigen vectors a and b agree entry-wise to the absolute tol.
#define EXPECT_VEC_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(vectorsNear, a, b, tol)
#define ASSERT_VEC_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(vectorsNear, a, b, tol)

/// A gradient tolerance relative to the gradient's size: `rel` times max(1, |expected|_inf),
/// because the finite-difference error scales with the magnitude of the function.
template <typename Derived>
double gradientTolerance(const Eigen::MatrixBase<Derived>& expected, double rel) {
  const double scale = expected.size() == 0 ? 0.0 : expected.cwiseAbs().maxCoeff();
  return rel * std::max(1.0, scale);
}
