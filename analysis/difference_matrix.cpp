#include "analysis/difference_matrix.h"

#include <algorithm>
#include <limits>

namespace plm::analysis {

void add_trial(PairCounts& counts, const Choice& t) {
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const int a = t.shown[i], b = t.shown[j];
      counts.shown(a, b) += 1;
      counts.shown(b, a) += 1;
    }
  counts.chosen(t.chosen_a, t.chosen_b) += 1;
  counts.chosen(t.chosen_b, t.chosen_a) += 1;
}

PairCounts count_pairs(int n, const std::vector<Choice>& trials) {
  PairCounts c{Eigen::MatrixXi::Zero(n, n), Eigen::MatrixXi::Zero(n, n)};
  for (const Choice& t : trials) add_trial(c, t);
  return c;
}

Eigen::MatrixXd difference_from_counts(const PairCounts& c) {
  const int n = static_cast<int>(c.shown.rows());
  Eigen::MatrixXd d(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      if (a == b) d(a, b) = 0.0;
      // A pair never shown carries no information: missing, never 0 or 1.
      else if (c.shown(a, b) == 0) d(a, b) = std::numeric_limits<double>::quiet_NaN();
      else d(a, b) = 1.0 - static_cast<double>(c.chosen(a, b)) / c.shown(a, b);
    }
  return d;
}

Coverage pair_coverage(const PairCounts& c) {
  const int n = static_cast<int>(c.shown.rows());
  std::vector<int> s;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) s.push_back(c.shown(a, b));
  Coverage cov;
  cov.pairs = static_cast<int>(s.size());
  if (s.empty()) return cov;
  std::sort(s.begin(), s.end());
  cov.missing = static_cast<int>(std::count(s.begin(), s.end(), 0));
  cov.min_shown = s.front();
  cov.max_shown = s.back();
  const size_t m = s.size() / 2;
  cov.median_shown = s.size() % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
  return cov;
}

}  // namespace plm::analysis
