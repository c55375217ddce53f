#include "analysis/triangle_null.h"

#include <numeric>

#include "analysis/difference_matrix.h"
#include "analysis/reliability.h"
#include "analysis/triangle_inequality.h"

namespace plm::analysis {
namespace {

// The six pairs of a trial's four screen positions.
constexpr int kPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// One of the six pairs of a trial, uniformly (portable: same null for a seed everywhere).
int random_pair(Random& g) { return g.below(6); }

// Refills `chosen` with one random answer per trial; shown counts never change.
void draw_chosen(Eigen::MatrixXi& chosen, const std::vector<Choice>& trials, Random& rng) {
  chosen.setZero();
  for (const Choice& t : trials) {
    const int* pair = kPairs[random_pair(rng)];
    const int a = t.shown[pair[0]], b = t.shown[pair[1]];
    chosen(a, b) += 1;
    chosen(b, a) += 1;
  }
}

// Mean, interval and p of the drawn fractions against the observed one.
void summarise(TriangleNull& r, double observed) {
  const std::vector<double>& f = r.fractions;
  r.fraction = std::accumulate(f.begin(), f.end(), 0.0) / f.size();
  r.lo = percentile(f, 0.025);
  r.hi = percentile(f, 0.975);
  long long at_least = 0;
  for (double x : f) at_least += x >= observed;
  // The +1 counts the observed answers as one more draw: p is never 0.
  r.p = (1.0 + at_least) / (1.0 + f.size());
}

}  // namespace

std::vector<Choice> random_answers(const std::vector<Choice>& trials, Random& rng) {
  std::vector<Choice> out = trials;
  for (Choice& t : out) {
    const int* pair = kPairs[random_pair(rng)];
    t.chosen_a = t.shown[pair[0]];
    t.chosen_b = t.shown[pair[1]];
  }
  return out;
}

TriangleNull triangle_null(int n, const std::vector<Choice>& trials, double observed, int permutations,
                           std::uint64_t seed) {
  TriangleNull r;
  r.seed = seed;
  // No complete triple (or nothing to draw): there is no fraction to compare.
  if (!present(observed) || permutations <= 0) return r;
  Random rng(seed);
  PairCounts counts = count_pairs(n, trials);
  r.fractions.reserve(permutations);
  for (int k = 0; k < permutations; ++k) {
    draw_chosen(counts.chosen, trials, rng);
    r.fractions.push_back(triangle_fraction(difference_from_counts(counts)));
  }
  r.permutations = permutations;
  summarise(r, observed);
  return r;
}

}  // namespace plm::analysis
