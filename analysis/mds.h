#pragma once
// Classical (Torgerson) multidimensional scaling of the difference matrix.
#include <Eigen/Core>

namespace plm::analysis {

struct MdsResult {
  Eigen::MatrixXd coords;       // #W by 2: map positions (same units as D)
  Eigen::VectorXd eigenvalues;  // #W: of B = -1/2 J D^2 J, descending
  double negative_share = 0;    // sum |negative eigenvalues| / sum |eigenvalues|: 0 = Euclidean
  double explained_2d = 0;      // (l1 + l2) / sum of positive eigenvalues
};

// Double centring of the squared distances and an eigen-decomposition; missing
// entries are imputed by the mean of the present off-diagonal entries first.
//   D  #W by #W, symmetric, NaN = missing
MdsResult classical_mds(const Eigen::MatrixXd& D);

}  // namespace plm::analysis
