#include "analysis/correlation.h"

#include <cmath>
#include <limits>

#include "analysis/difference_matrix.h"

namespace plm::analysis {

double pearson_upper(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, int* pairs_used) {
  const int n = static_cast<int>(A.rows());
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int m = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double x = A(a, b), y = B(a, b);
      if (!present(x) || !present(y)) continue;
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, ++m;
    }
  if (pairs_used) *pairs_used = m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m < 3) return nan;
  // Centred sums from raw sums; values are in [0, 1] so cancellation is harmless.
  const double vx = sxx - sx * sx / m, vy = syy - sy * sy / m, cxy = sxy - sx * sy / m;
  if (vx <= 1e-15 || vy <= 1e-15) return nan;
  return cxy / std::sqrt(vx * vy);
}

double spearman_brown(double r) {
  if (!(r == r) || r <= -1.0) return std::numeric_limits<double>::quiet_NaN();
  return 2.0 * r / (1.0 + r);
}

}  // namespace plm::analysis
