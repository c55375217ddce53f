#include "analysis/triangle_inequality.h"

#include <algorithm>
#include <limits>

#include "analysis/difference_matrix.h"

namespace plm::analysis {
namespace {

// Calls visit(a, b, c) for the three inequalities "side (a,b) is no longer
// than the detour through c" of every unordered triple with all entries present.
template <class Visit>
void for_each_inequality(const Eigen::MatrixXd& D, Visit&& visit) {
  const int n = static_cast<int>(D.rows());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!present(D(i, j))) continue;
      for (int k = j + 1; k < n; ++k) {
        if (!present(D(i, k)) || !present(D(j, k))) continue;
        visit(i, j, k);
        visit(i, k, j);
        visit(j, k, i);
      }
    }
}

double ratio(long long satisfied, long long total) {
  return total ? static_cast<double>(satisfied) / total : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

TriangleReport check_triangle_inequality(const Eigen::MatrixXd& D, double tolerance) {
  TriangleReport r;
  for_each_inequality(D, [&](int a, int b, int c) {
    const double v = D(a, b) - D(a, c) - D(c, b);
    ++r.total;
    if (v <= tolerance) ++r.satisfied;
    else r.failures.push_back({a, b, c, v});
  });
  r.fraction = ratio(r.satisfied, r.total);
  std::stable_sort(r.failures.begin(), r.failures.end(),
                   [](const TriangleFailure& x, const TriangleFailure& y) { return x.violation > y.violation; });
  return r;
}

double triangle_fraction(const Eigen::MatrixXd& D, double tolerance) {
  long long satisfied = 0, total = 0;
  for_each_inequality(D, [&](int a, int b, int c) {
    ++total;
    if (D(a, b) - D(a, c) - D(c, b) <= tolerance) ++satisfied;
  });
  return ratio(satisfied, total);
}

}  // namespace plm::analysis
