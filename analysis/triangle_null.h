#pragma once
// The null of the triangle-inequality fraction: what the same trials give when
// they are answered at random. A saturated D (every pair rarely chosen, so most
// entries near 1) satisfies almost every triangle whatever the answers, so the
// observed fraction says something only when it stands above this null.
#include <cstdint>
#include <limits>
#include <vector>

#include "analysis/choice.h"
#include "stimuli/random.h"

namespace plm::analysis {

struct TriangleNull {
  int permutations = 0;    // random answer sets drawn (0 when no triple is complete)
  std::uint64_t seed = 0;  // of the one generator they were drawn from
  double fraction = std::numeric_limits<double>::quiet_NaN();  // mean of the null fractions
  double lo = std::numeric_limits<double>::quiet_NaN();        // their 2.5 percentile
  double hi = std::numeric_limits<double>::quiet_NaN();        // their 97.5 percentile
  double p = std::numeric_limits<double>::quiet_NaN();  // (1 + #{null >= observed}) / (1 + permutations)
  std::vector<double> fractions;  // one per permutation, in draw order
};

// One set of random answers to the same trials: each trial keeps its participant
// and its four walkers; its chosen pair becomes one of its six pairs, uniformly
// (one portable draw from `rng` per trial, in trial order).
std::vector<Choice> random_answers(const std::vector<Choice>& trials, Random& rng);

// `permutations` random answer sets drawn in turn from one mt19937_64 seeded with
// `seed`, exactly as consecutive random_answers calls would; each gives D (shown
// counts as observed, chosen counts from the random pairs) and its fraction.
//   n         number of walkers (indices in `trials` are in [0, n))
//   observed  the observed triangle fraction, which p is measured against
TriangleNull triangle_null(int n, const std::vector<Choice>& trials, double observed, int permutations,
                           std::uint64_t seed);

}  // namespace plm::analysis
