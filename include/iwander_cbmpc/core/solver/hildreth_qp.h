// The QP of the solver's face predictor (step 7 of slsqp_ocp_solver.cpp), solved by dual
// coordinate ascent (Hildreth's method):
//
//   min_d 1/2 |d - d0|^2   s.t.   values[c] + A_c^T d >= 0,   c = 0 .. rows - 1,
//
// A_c the c-th column of `a`. Each sweep updates every multiplier in turn to its
// non-negative optimum with the others fixed; it stops after `sweeps` or once no update moved d
// by more than `tol`. The predictor only steers the working set, so an approximate answer is
// enough: the exact check after SLSQP is the guarantee.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace iwander_cbmpc {

/// d = d0 on entry, the (approximate) solution on return. `norms[c]` = |A_c|^2 (a row of
/// norm <= 1e-12 is skipped); `multipliers` holds at least `rows` entries and returns them.
void hildrethQp(const Eigen::MatrixXd& a, Eigen::Index rows, const std::vector<double>& values,
                const Eigen::VectorXd& norms, int sweeps, double tol,
                Eigen::VectorXd& multipliers, Eigen::VectorXd& d);

}  // namespace iwander_cbmpc
