// Portable random draws: pinned to the standard's mt19937_64 output, so a
// seed gives the same plan, bootstrap and fit start on every standard library.
#include "stimuli/random.h"

#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

namespace plm {
namespace {

TEST(Random, BitsAreTheStandardsMt19937_64) {
  // [rand.predef]: the 10000th output of a default-seeded (5489) mt19937_64.
  Random r(5489);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r.bits();
  EXPECT_EQ(x, 9981545732273789042ull);
}

TEST(Random, UnitIsTheTop53BitsOfTheFirstOutput) {
  Random r(5489);
  // The first output of mt19937_64 seeded 5489 is 14514284786278117030.
  EXPECT_EQ(r.unit(), double(14514284786278117030ull >> 11) / 9007199254740992.0);
}

TEST(Random, BelowIsUniformAndInRange) {
  Random r(7);
  std::vector<int> count(6, 0);
  const int n = 60000;
  for (int i = 0; i < n; ++i) {
    const int k = r.below(6);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 6);
    ++count[size_t(k)];
  }
  // Chi-square with 5 degrees of freedom: above 20.5 happens with p < 0.001.
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / 6.0) * (c - n / 6.0) / (n / 6.0);
  EXPECT_LT(chi2, 20.5);
}

TEST(Random, SameSeedSameDrawsAndStreamsDiffer) {
  Random a(42), b(42), c(42, 1), d(42, 2);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.gaussian(), b.gaussian());
    EXPECT_EQ(a.below(1000), b.below(1000));
  }
  EXPECT_NE(c.bits(), d.bits());
}

TEST(Random, ShuffleIsAPermutationAndPinned) {
  std::vector<int> v(10);
  std::iota(v.begin(), v.end(), 0);
  Random r(1);
  r.shuffle(v);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sorted[size_t(i)], i);
  // Pinned: a change of the shuffle or of below() changes every seeded result.
  EXPECT_EQ(v, (std::vector<int>{1, 7, 3, 9, 4, 0, 5, 2, 6, 8}));
  Random q(42);
  std::vector<int> draws;
  for (int i = 0; i < 5; ++i) draws.push_back(q.below(1000));
  EXPECT_EQ(draws, (std::vector<int>{406, 824, 450, 662, 381}));
}

TEST(Random, GaussianAndExponentialHaveTheirMoments) {
  Random r(3);
  double s = 0, s2 = 0, e = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double g = r.gaussian();
    s += g, s2 += g * g;
    e += r.exponential();
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  EXPECT_NEAR(e / n, 1.0, 0.02);
}

}  // namespace
}  // namespace plm
