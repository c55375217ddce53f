#include "metric/nnls.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace plm {

namespace {

// Least squares on the passive columns only; other entries are zero.
Eigen::VectorXd solve_passive(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const std::vector<char>& passive) {
  const int n = static_cast<int>(A.cols());
  std::vector<int> cols;
  for (int i = 0; i < n; ++i)
    if (passive[i]) cols.push_back(i);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  if (cols.empty()) return z;
  Eigen::MatrixXd Ap(A.rows(), cols.size());
  for (size_t k = 0; k < cols.size(); ++k) Ap.col(k) = A.col(cols[k]);
  // Pivoted QR gives a basic solution even when the passive columns are dependent.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ap);
  qr.setThreshold(1e-12);
  const Eigen::VectorXd zp = qr.solve(b);
  for (size_t k = 0; k < cols.size(); ++k) z[cols[k]] = zp[k];
  return z;
}

}  // namespace

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const std::vector<bool>& free, int max_iterations) {
  const int n = static_cast<int>(A.cols());
  NnlsResult r;
  r.x = Eigen::VectorXd::Zero(n);
  if (n == 0) {
    r.residual = b.norm();
    r.converged = true;
    return r;
  }
  auto is_free = [&](int i) { return !free.empty() && free[i]; };
  if (max_iterations <= 0) max_iterations = 3 * n + 30;
  // Tolerance on the gradient, relative to the problem's size.
  const double tol = 1e-10 * std::max(1.0, A.norm() * std::max(1.0, b.norm()));
  std::vector<char> passive(n, 0), blocked(n, 0);
  for (int i = 0; i < n; ++i) passive[i] = is_free(i);
  // Start from the least-squares fit of the free columns alone (x = 0 elsewhere).
  Eigen::VectorXd x = solve_passive(A, b, passive);
  for (int iter = 0; iter < max_iterations; ++iter) {
    // Gradient of −½‖Ax−b‖²: w = Aᵀ(b − Ax); a zero column with w > 0 would lower the residual.
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    int t = -1;
    double best = tol;
    for (int i = 0; i < n; ++i)
      if (!passive[i] && !blocked[i] && w[i] > best) best = w[i], t = i;
    if (t < 0) {
      r.converged = true;
      break;
    }
    passive[t] = 1;
    r.iterations = iter + 1;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      Eigen::VectorXd z = solve_passive(A, b, passive);
      // If the entering column got a non-positive value, the subproblem made no progress: stop it.
      if (passive[t] && !is_free(t) && z[t] <= 0 && inner == 0) {
        passive[t] = 0;
        z = solve_passive(A, b, passive);
        x = z;
        for (int i = 0; i < n; ++i)
          if (!is_free(i) && x[i] < 0) x[i] = 0;
        // Numerically dependent on the passive set: do not offer it again until the set changes.
        blocked[t] = 1;
        break;
      }
      if (inner == 0) std::fill(blocked.begin(), blocked.end(), 0);
      double alpha = 2.0;
      for (int i = 0; i < n; ++i)
        if (passive[i] && !is_free(i) && z[i] <= 0) alpha = std::min(alpha, x[i] / (x[i] - z[i]));
      if (alpha > 1.0) {
        x = z;
        break;
      }
      // Step towards z until the first constrained variable reaches zero, then drop it.
      x += alpha * (z - x);
      for (int i = 0; i < n; ++i)
        if (passive[i] && !is_free(i) && x[i] <= 1e-14) passive[i] = 0, x[i] = 0;
    }
  }
  for (int i = 0; i < n; ++i)
    if (!is_free(i) && x[i] < 0) x[i] = 0;
  r.x = x;
  r.residual = (A * x - b).norm();
  return r;
}

}  // namespace plm
