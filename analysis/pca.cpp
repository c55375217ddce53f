#include "analysis/pca.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "analysis/impute.h"

namespace plm::analysis {

PcaResult pca_rows(const Eigen::MatrixXd& D) {
  PcaResult r;
  const int n = static_cast<int>(D.rows());
  if (n == 0) return r;
  Eigen::MatrixXd X = impute_column_mean(D);
  // Centre the columns so the components describe spread, not the mean row.
  X.rowwise() -= X.colwise().mean();
  const Eigen::MatrixXd cov = X.transpose() * X / std::max(1, n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  // Eigen returns ascending eigenvalues; components are wanted largest first.
  const int m = static_cast<int>(cov.rows());
  r.loadings.resize(m, m);
  r.explained_variance.resize(m);
  const double total = std::max(0.0, eig.eigenvalues().sum());
  for (int c = 0; c < m; ++c) {
    Eigen::VectorXd v = eig.eigenvectors().col(m - 1 - c);
    // Fix the sign: an eigenvector is defined up to sign; make the largest |loading| positive.
    Eigen::Index k;
    v.cwiseAbs().maxCoeff(&k);
    if (v(k) < 0) v = -v;
    r.loadings.col(c) = v;
    const double lambda = std::max(0.0, eig.eigenvalues()(m - 1 - c));
    r.explained_variance(c) = total > 0 ? lambda / total : 0.0;
  }
  r.scores = X * r.loadings;
  r.order.resize(n);
  std::iota(r.order.begin(), r.order.end(), 0);
  std::stable_sort(r.order.begin(), r.order.end(),
                   [&](int a, int b) { return r.scores(a, 0) < r.scores(b, 0); });
  return r;
}

}  // namespace plm::analysis
