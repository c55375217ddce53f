#pragma once
// Non-negative least squares by Lawson–Hanson (active set), with optional
// free (unconstrained) columns such as an intercept. Debian's Eigen 3.4 has
// no NNLS module, so this is ours; each subproblem is solved by a
// column-pivoting Householder QR, which also copes with rank deficiency.
#include <Eigen/Core>
#include <vector>

namespace plm {

struct NnlsResult {
  Eigen::VectorXd x;      // #cols solution; x_i >= 0 unless column i is free
  double residual = 0.0;  // ‖A x − b‖
  int iterations = 0;     // outer iterations (columns added)
  bool converged = false; // KKT conditions met within tolerance
};

// min ‖A x − b‖² subject to x_i ≥ 0 for every i with free[i] == false.
//   A     m by n (any shape: tall, square, wide, rank-deficient)
//   b     m
//   free  n flags, or empty (all constrained)
NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const std::vector<bool>& free = {},
                int max_iterations = 0);

}  // namespace plm
