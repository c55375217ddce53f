#pragma once
// Filling missing matrix entries for methods that need complete data.
#include <Eigen/Core>

namespace plm::analysis {

// Replaces each NaN by the mean of the present entries of its column (0 when the
// whole column is missing). PCA, k-means and MDS use this: a missing pair then
// carries no pull in either direction along that coordinate. The matrix stays
// as it was (not re-symmetrised) because its rows are treated as points.
//   D  #W by #W, NaN = missing; returns #W by #W, no NaN
Eigen::MatrixXd impute_column_mean(const Eigen::MatrixXd& D);

// Symmetric variant for MDS: NaN(a,b) is replaced by the mean of all present
// off-diagonal entries, keeping the matrix symmetric.
Eigen::MatrixXd impute_global_mean(const Eigen::MatrixXd& D);

}  // namespace plm::analysis
