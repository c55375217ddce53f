#include "analysis/triangle_inequality.h"

#include <algorithm>
#include <limits>

#include "analysis/difference_matrix.h"

namespace plm::analysis {

TriangleReport check_triangle_inequality(const Eigen::MatrixXd& D, double tolerance) {
  TriangleReport r;
  const int n = static_cast<int>(D.rows());
  // Checks "side (a,b) is no longer than the detour through c".
  auto check = [&](int a, int b, int c) {
    const double v = D(a, b) - D(a, c) - D(c, b);
    ++r.total;
    if (v <= tolerance) ++r.satisfied;
    else r.failures.push_back({a, b, c, v});
  };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!present(D(i, j))) continue;
      for (int k = j + 1; k < n; ++k) {
        if (!present(D(i, k)) || !present(D(j, k))) continue;
        check(i, j, k);
        check(i, k, j);
        check(j, k, i);
      }
    }
  r.fraction = r.total ? static_cast<double>(r.satisfied) / r.total : std::numeric_limits<double>::quiet_NaN();
  std::stable_sort(r.failures.begin(), r.failures.end(),
                   [](const TriangleFailure& x, const TriangleFailure& y) { return x.violation > y.violation; });
  return r;
}

}  // namespace plm::analysis
