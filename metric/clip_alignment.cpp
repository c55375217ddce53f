#include "metric/clip_alignment.h"

namespace plm {

Eigen::VectorXd cyclic_diagonal_means(const Eigen::MatrixXd& D) {
  const int n = static_cast<int>(D.rows());
  Eigen::VectorXd m = Eigen::VectorXd::Zero(n);
  for (int phi = 0; phi < n; ++phi) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += D(i, (i + phi) % n);
    m[phi] = s / n;
  }
  return m;
}

PhaseAlignment best_cyclic_phase(const Eigen::MatrixXd& D) {
  PhaseAlignment best;
  if (D.rows() == 0) return best;
  const Eigen::VectorXd m = cyclic_diagonal_means(D);
  Eigen::Index at = 0;
  best.mean = m.minCoeff(&at);
  best.phase = static_cast<int>(at);
  return best;
}

}  // namespace plm
