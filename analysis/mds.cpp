#include "analysis/mds.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "analysis/impute.h"

namespace plm::analysis {

MdsResult classical_mds(const Eigen::MatrixXd& D) {
  MdsResult r;
  const int n = static_cast<int>(D.rows());
  r.coords = Eigen::MatrixXd::Zero(n, 2);
  if (n == 0) return r;
  const Eigen::MatrixXd X = impute_global_mean(D);
  // Symmetrise: rows are data points elsewhere, but MDS needs a symmetric D.
  const Eigen::MatrixXd S = 0.5 * (X + X.transpose());
  const Eigen::MatrixXd D2 = S.cwiseProduct(S);
  // B = -1/2 J D^2 J with J = I - 11^T/n: the Gram matrix if D were Euclidean.
  const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(n, n) - Eigen::MatrixXd::Constant(n, n, 1.0 / n);
  const Eigen::MatrixXd B = -0.5 * J * D2 * J;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B);
  r.eigenvalues = eig.eigenvalues().reverse();
  double pos = 0, neg = 0;
  for (int i = 0; i < n; ++i) (r.eigenvalues(i) > 0 ? pos : neg) += std::abs(r.eigenvalues(i));
  r.negative_share = pos + neg > 0 ? neg / (pos + neg) : 0.0;
  double top = 0;
  for (int c = 0; c < std::min(2, n); ++c) {
    const double lambda = r.eigenvalues(c);
    if (lambda <= 0) continue;
    top += lambda;
    Eigen::VectorXd v = eig.eigenvectors().col(n - 1 - c);
    // Fix the sign like PCA: largest absolute coordinate positive.
    Eigen::Index k;
    v.cwiseAbs().maxCoeff(&k);
    if (v(k) < 0) v = -v;
    r.coords.col(c) = v * std::sqrt(lambda);
  }
  r.explained_2d = pos > 0 ? top / pos : 0.0;
  return r;
}

}  // namespace plm::analysis
