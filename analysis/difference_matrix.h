#pragma once
// The perceptual difference matrix of docs/definitions.md: D(a,b) = 1 - chosen/shown over
// answered trials, D(a,a) = 0, a pair never shown together is missing (NaN).
#include <vector>

#include <Eigen/Core>

#include "analysis/choice.h"

namespace plm::analysis {

// Symmetric pair counts over answered trials.
struct PairCounts {
  Eigen::MatrixXi shown;   // #W by #W: trials in which a and b were both on screen
  Eigen::MatrixXi chosen;  // #W by #W: trials in which {a,b} was the chosen pair
};

// Counts every trial: each of its 6 pairs gets shown += 1, the chosen pair chosen += 1.
//   n        number of walkers (indices in `trials` are in [0, n))
//   trials   answered trials
PairCounts count_pairs(int n, const std::vector<Choice>& trials);

// Adds one trial's counts into `counts` (sized n by n).
void add_trial(PairCounts& counts, const Choice& trial);

// D = 1 - chosen/shown per off-diagonal pair, 0 on the diagonal, NaN where shown = 0.
//   returns #W by #W, symmetric, values in [0, 1] or NaN
Eigen::MatrixXd difference_from_counts(const PairCounts& counts);

// How evenly the pairs a < b were shown.
struct Coverage {
  int pairs = 0;          // n(n-1)/2
  int missing = 0;        // pairs never shown
  int min_shown = 0, max_shown = 0;
  double median_shown = 0;
};
Coverage pair_coverage(const PairCounts& counts);

// True when a matrix entry is present (not missing).
inline bool present(double d) { return d == d; }

}  // namespace plm::analysis
