// The face predictor's QP (core/solver/hildreth_qp.h) on problems solved by hand.
#include <gtest/gtest.h>

#include <vector>

#include "iwander_cbmpc/core/solver/hildreth_qp.h"

using namespace iwander_cbmpc;

namespace {

struct Qp {
  Eigen::MatrixXd a;
  std::vector<double> values;
  Eigen::VectorXd norms;
};

Qp make(const std::vector<Eigen::Vector2d>& rows, const std::vector<double>& values) {
  Qp q;
  q.a.resize(2, static_cast<Eigen::Index>(rows.size()));
  q.norms.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t c = 0; c < rows.size(); ++c) {
    q.a.col(static_cast<Eigen::Index>(c)) = rows[c];
    q.norms[static_cast<Eigen::Index>(c)] = rows[c].squaredNorm();
  }
  q.values = values;
  return q;
}

}  // namespace

TEST(HildrethQp, ProjectsOntoOneViolatedHalfPlane) {
  // d_x >= 1 (values -1, A = (1, 0)) from d0 = (0, 2): the projection (1, 2), multiplier 1.
  const Qp q = make({{1.0, 0.0}}, {-1.0});
  Eigen::VectorXd d(2);
  d << 0.0, 2.0;
  Eigen::VectorXd lambda(1);
  hildrethQp(q.a, 1, q.values, q.norms, 50, 1e-12, lambda, d);
  EXPECT_NEAR(d[0], 1.0, 1e-12);
  EXPECT_NEAR(d[1], 2.0, 1e-12);
  EXPECT_NEAR(lambda[0], 1.0, 1e-12);
}

TEST(HildrethQp, LeavesAFeasibleStartAlone) {
  const Qp q = make({{1.0, 0.0}, {0.0, 1.0}}, {0.5, 0.5});  // d_x >= -0.5, d_y >= -0.5
  Eigen::VectorXd d = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd lambda(2);
  hildrethQp(q.a, 2, q.values, q.norms, 50, 1e-12, lambda, d);
  EXPECT_EQ(d, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(lambda, Eigen::VectorXd::Zero(2));
}

TEST(HildrethQp, ReachesTheCornerOfTwoObliqueHalfPlanes) {
  // d_x + d_y >= 2 and d_x - d_y >= 0 from 0: the nearest point of the wedge is (1, 1), both
  // active; KKT: d = sum lambda_c A_c = lambda_1 (1, 1) + lambda_2 (1, -1) -> lambda = (1, 0).
  const Qp q = make({{1.0, 1.0}, {1.0, -1.0}}, {-2.0, 0.0});
  Eigen::VectorXd d = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd lambda(2);
  hildrethQp(q.a, 2, q.values, q.norms, 200, 1e-14, lambda, d);
  EXPECT_NEAR(d[0], 1.0, 1e-9);
  EXPECT_NEAR(d[1], 1.0, 1e-9);
  EXPECT_NEAR(lambda[0], 1.0, 1e-9);
  EXPECT_NEAR(lambda[1], 0.0, 1e-9);
}

TEST(HildrethQp, OnlyTheFirstRowsCountAndNullRowsAreSkipped) {
  // Row 1 (d_y >= 5) is beyond `rows` = 1; row 0 has zero norm. Nothing moves.
  Qp q = make({{0.0, 0.0}, {0.0, 1.0}}, {-1.0, -5.0});
  Eigen::VectorXd d = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd lambda(2);
  hildrethQp(q.a, 1, q.values, q.norms, 50, 1e-12, lambda, d);
  EXPECT_EQ(d, Eigen::VectorXd::Zero(2));
}
