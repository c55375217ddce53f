#pragma once
// Correlation of two matrices over the pairs a < b present in both.
#include <Eigen/Core>

namespace plm::analysis {

// Pearson r of the upper triangles (a < b) of A and B over entries present
// (not NaN) in both. NaN when fewer than 3 pairs or either side is constant.
//   A, B  #W by #W
double pearson_upper(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, int* pairs_used = nullptr);

// Spearman-Brown prophecy for doubling the data: 2r / (1 + r).
double spearman_brown(double r);

}  // namespace plm::analysis
