#pragma once
// Principal component analysis of the rows of the difference matrix.
#include <vector>

#include <Eigen/Core>

namespace plm::analysis {

struct PcaResult {
  Eigen::MatrixXd loadings;        // #W by #C: component directions (columns), unit length
  Eigen::MatrixXd scores;          // #W by #C: each walker's coordinates on the components
  Eigen::VectorXd explained_variance;  // #C: share of the total variance per component, descending
  std::vector<int> order;          // walker indices sorted by first-component score, ascending
};

// PCA treating each row of D as a point in R^#W. Missing entries (NaN) are
// imputed by their column mean first (see impute.h); columns are then centred.
// Each component's sign is fixed so that its largest absolute loading is positive.
//   D  #W by #W, NaN = missing
PcaResult pca_rows(const Eigen::MatrixXd& D);

}  // namespace plm::analysis
