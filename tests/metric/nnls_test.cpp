// Lawson–Hanson NNLS: known solutions and the KKT conditions on varied shapes.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "metric/nnls.h"

namespace {

// KKT for min ‖Ax−b‖², x ≥ 0 on constrained entries: x ≥ 0, g = Aᵀ(Ax−b) ≥ 0 where x = 0,
// g = 0 where x > 0 (and on free entries), i.e. x_i·g_i = 0.
void expect_kkt(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                const std::vector<bool>& free = {}) {
  const Eigen::VectorXd g = A.transpose() * (A * x - b);
  const double tol = 1e-7 * std::max(1.0, A.norm() * b.norm());
  for (int i = 0; i < x.size(); ++i) {
    const bool f = !free.empty() && free[i];
    if (f) {
      EXPECT_NEAR(g[i], 0.0, tol) << "free entry " << i;
      continue;
    }
    EXPECT_GE(x[i], 0.0) << "entry " << i;
    EXPECT_NEAR(x[i] * g[i], 0.0, tol) << "complementary slackness, entry " << i;
    if (x[i] == 0.0) {
      EXPECT_GE(g[i], -tol) << "gradient sign on the zero set, entry " << i;
    }
  }
}

TEST(Nnls, RecoversNonNegativeSolutionOfConsistentSystem) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd A(30, 6);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
  Eigen::VectorXd x0(6);
  x0 << 1.0, 0.0, 2.5, 0.0, 0.3, 4.0;
  const auto r = plm::nnls(A, A * x0);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.x - x0).norm(), 1e-9);
  EXPECT_LT(r.residual, 1e-9);
  expect_kkt(A, A * x0, r.x);
}

TEST(Nnls, ClampsWhereUnconstrainedSolutionIsNegative) {
  // Unconstrained solution of this 2×2 system is (−1, 2); NNLS must give x1 = 0 and
  // the best x2 for the first column dropped: x2 = (a2·b)/(a2·a2).
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 1, 1, 1;
  const Eigen::VectorXd xu = Eigen::Vector2d(-1, 2);
  const Eigen::VectorXd b = A * xu;  // (−1, 2, 1)
  const auto r = plm::nnls(A, b);
  EXPECT_EQ(r.x[0], 0.0);
  EXPECT_NEAR(r.x[1], (A.col(1).dot(b)) / A.col(1).squaredNorm(), 1e-12);
  expect_kkt(A, b, r.x);
}

TEST(Nnls, RankDeficientColumns) {
  // Column 2 = column 0 + column 1: many minimisers; any must satisfy KKT and reach the least residual.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd A(20, 4);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
  A.col(2) = A.col(0) + A.col(1);
  Eigen::VectorXd b(20);
  for (int i = 0; i < 20; ++i) b[i] = n(rng);
  const auto r = plm::nnls(A, b);
  expect_kkt(A, b, r.x);
  // Same residual as a brute-force search over the passive sets (2^4 subsets).
  double best = b.norm();
  for (int mask = 1; mask < 16; ++mask) {
    std::vector<int> cols;
    for (int i = 0; i < 4; ++i)
      if (mask & (1 << i)) cols.push_back(i);
    Eigen::MatrixXd As(20, cols.size());
    for (size_t k = 0; k < cols.size(); ++k) As.col(k) = A.col(cols[k]);
    const Eigen::VectorXd xs = As.completeOrthogonalDecomposition().solve(b);
    if ((xs.array() >= -1e-12).all()) best = std::min(best, (As * xs - b).norm());
  }
  EXPECT_NEAR(r.residual, best, 1e-8);
}

TEST(Nnls, WideProblemMoreColumnsThanRows) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd A(5, 12);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = u(rng);
  Eigen::VectorXd b(5);
  b << 1, -2, 3, 0.5, 2;
  const auto r = plm::nnls(A, b);
  EXPECT_TRUE(r.converged);
  expect_kkt(A, b, r.x);
  int positive = 0;
  for (int i = 0; i < 12; ++i) positive += r.x[i] > 0;
  EXPECT_LE(positive, 5) << "a basic solution uses at most rank(A) columns";
}

TEST(Nnls, FreeInterceptMayBeNegative) {
  // y = −3 + 2·a + 0·b: the intercept is free and negative, the weights non-negative.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd A(40, 3);
  Eigen::VectorXd y(40);
  for (int i = 0; i < 40; ++i) {
    A(i, 0) = u(rng), A(i, 1) = u(rng), A(i, 2) = 1.0;
    y[i] = -3.0 + 2.0 * A(i, 0) - 1.5 * A(i, 1);  // the −1.5 must be clamped to 0
  }
  std::vector<bool> free = {false, false, true};
  const auto r = plm::nnls(A, y, free);
  EXPECT_EQ(r.x[1], 0.0);
  EXPECT_LT(r.x[2], -3.0);  // the intercept absorbs the dropped negative column's mean
  expect_kkt(A, y, r.x, free);
}

TEST(Nnls, ZeroRightHandSideGivesZero) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  const auto r = plm::nnls(A, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(r.x.norm(), 0.0);
}

}  // namespace
