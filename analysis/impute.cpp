#include "analysis/impute.h"

#include "analysis/difference_matrix.h"

namespace plm::analysis {

Eigen::MatrixXd impute_column_mean(const Eigen::MatrixXd& D) {
  Eigen::MatrixXd X = D;
  for (int c = 0; c < X.cols(); ++c) {
    double sum = 0;
    int count = 0;
    for (int r = 0; r < X.rows(); ++r)
      if (present(X(r, c))) sum += X(r, c), ++count;
    const double mean = count ? sum / count : 0.0;
    for (int r = 0; r < X.rows(); ++r)
      if (!present(X(r, c))) X(r, c) = mean;
  }
  return X;
}

Eigen::MatrixXd impute_global_mean(const Eigen::MatrixXd& D) {
  double sum = 0;
  int count = 0;
  for (int r = 0; r < D.rows(); ++r)
    for (int c = 0; c < D.cols(); ++c)
      if (r != c && present(D(r, c))) sum += D(r, c), ++count;
  const double mean = count ? sum / count : 0.0;
  Eigen::MatrixXd X = D;
  for (int r = 0; r < X.rows(); ++r)
    for (int c = 0; c < X.cols(); ++c)
      if (!present(X(r, c))) X(r, c) = mean;
  return X;
}

}  // namespace plm::analysis
