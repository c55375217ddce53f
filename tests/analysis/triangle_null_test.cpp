// The triangle-inequality null: the same trials answered at random. Checked
// against an exact enumeration, a direct recomputation of every permutation,
// fixed draws, and the negative control of a study whose answers are random.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "analysis/difference_matrix.h"
#include "analysis/reliability.h"
#include "analysis/triangle_inequality.h"
#include "analysis/triangle_null.h"
#include "sim_study.h"

namespace pa = plm::analysis;
using pa::Choice;

namespace {

using plm::analysis::testing::trial;

double observed_fraction(int n, const std::vector<Choice>& trials) {
  return pa::check_triangle_inequality(pa::difference_from_counts(pa::count_pairs(n, trials))).fraction;
}

// Index of {a, b} among the six pairs of the trial's screen positions, in the
// order (0,1) (0,2) (0,3) (1,2) (1,3) (2,3); -1 when it is not one of them.
int pair_index(const Choice& t) {
  int k = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++k)
      if ((t.shown[i] == t.chosen_a && t.shown[j] == t.chosen_b) ||
          (t.shown[i] == t.chosen_b && t.shown[j] == t.chosen_a))
        return k;
  return -1;
}

// Five walkers in three trials, every pair shown (W3, W4 in all three, the
// others in two): small enough to enumerate all 6^3 answer sets.
const std::vector<Choice> kSmall = {trial({0, 1, 3, 4}, 0, 1), trial({1, 2, 3, 4}, 1, 2), trial({0, 2, 3, 4}, 3, 4)};

// The exact null: every one of the 6^T answer sets is equally likely.
std::vector<double> enumerate_null(int n, const std::vector<Choice>& trials) {
  std::vector<double> out;
  const int sets = static_cast<int>(std::pow(6, trials.size()));
  static constexpr int kPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (int code = 0; code < sets; ++code) {
    std::vector<Choice> answered = trials;
    int c = code;
    for (Choice& t : answered) {
      t.chosen_a = t.shown[kPairs[c % 6][0]];
      t.chosen_b = t.shown[kPairs[c % 6][1]];
      c /= 6;
    }
    out.push_back(observed_fraction(n, answered));
  }
  return out;
}

}  // namespace

TEST(TriangleNull, FourWalkersAlwaysTogetherCannotBreakATriangle) {
  // With all four walkers on every screen, x_ac + x_cb <= 1 for the chosen
  // shares x, so D(a,b) <= D(a,c) + D(c,b) whatever the answers: null = 1 exactly.
  const std::vector<Choice> t = {trial({0, 1, 2, 3}, 0, 1), trial({3, 1, 2, 0}, 2, 0), trial({2, 3, 0, 1}, 1, 3),
                                 trial({1, 0, 3, 2}, 0, 1)};
  const double obs = observed_fraction(4, t);
  ASSERT_DOUBLE_EQ(obs, 1.0);
  const pa::TriangleNull r = pa::triangle_null(4, t, obs, 100, 9);
  EXPECT_EQ(r.permutations, 100);
  EXPECT_DOUBLE_EQ(r.fraction, 1.0);
  EXPECT_DOUBLE_EQ(r.lo, 1.0);
  EXPECT_DOUBLE_EQ(r.hi, 1.0);
  EXPECT_DOUBLE_EQ(r.p, 1.0);  // every permutation ties the observed: (1 + 100) / (1 + 100)
}

TEST(TriangleNull, EveryPermutationMatchesADirectRecomputation) {
  const int n = 5, R = 300;
  const double obs = observed_fraction(n, kSmall);
  const pa::TriangleNull r = pa::triangle_null(n, kSmall, obs, R, 123);
  ASSERT_EQ(r.fractions.size(), static_cast<size_t>(R));
  // The same generator, answer set by answer set, counted from scratch.
  plm::Random rng(123);
  int at_least = 0;
  for (int k = 0; k < R; ++k) {
    const std::vector<Choice> answers = pa::random_answers(kSmall, rng);
    ASSERT_EQ(answers.size(), kSmall.size());
    for (size_t i = 0; i < answers.size(); ++i) {
      EXPECT_EQ(answers[i].shown, kSmall[i].shown);  // the same four walkers, same places
      EXPECT_GE(pair_index(answers[i]), 0) << "chosen pair not on screen";
      EXPECT_NE(answers[i].chosen_a, answers[i].chosen_b);
    }
    const pa::PairCounts c = pa::count_pairs(n, answers);
    EXPECT_EQ(c.shown, pa::count_pairs(n, kSmall).shown);  // shown counts never change
    const double f = pa::check_triangle_inequality(pa::difference_from_counts(c)).fraction;
    EXPECT_DOUBLE_EQ(r.fractions[k], f) << "permutation " << k;
    at_least += f >= obs;
  }
  EXPECT_DOUBLE_EQ(r.fraction, std::accumulate(r.fractions.begin(), r.fractions.end(), 0.0) / R);
  EXPECT_DOUBLE_EQ(r.lo, pa::percentile(r.fractions, 0.025));
  EXPECT_DOUBLE_EQ(r.hi, pa::percentile(r.fractions, 0.975));
  EXPECT_DOUBLE_EQ(r.p, (1.0 + at_least) / (1.0 + R));
}

TEST(TriangleNull, AgreesWithTheExactEnumeration) {
  const int n = 5, R = 20000;
  const std::vector<double> exact = enumerate_null(n, kSmall);
  ASSERT_EQ(exact.size(), 216u);
  const double mean = std::accumulate(exact.begin(), exact.end(), 0.0) / exact.size();
  double var = 0;
  for (double f : exact) var += (f - mean) * (f - mean) / exact.size();
  ASSERT_GT(var, 0);  // some answer sets do break a triangle
  const double obs = observed_fraction(n, kSmall);
  const pa::TriangleNull r = pa::triangle_null(n, kSmall, obs, R, 77);
  EXPECT_NEAR(r.fraction, mean, 5 * std::sqrt(var / R));
  EXPECT_GE(r.lo, *std::min_element(exact.begin(), exact.end()));
  EXPECT_LE(r.hi, 1.0);
  // p estimates P(random answers score >= observed), which the enumeration gives exactly.
  for (const double against : {obs, 1.0, mean}) {
    const pa::TriangleNull q = pa::triangle_null(n, kSmall, against, R, 77);
    const double share = std::count_if(exact.begin(), exact.end(), [&](double f) { return f >= against; }) / 216.0;
    EXPECT_NEAR(q.p, share, 5 * std::sqrt(share * (1 - share) / R) + 1.0 / R) << "against " << against;
  }
}

TEST(TriangleNull, DrawsAreFixedForASeed) {
  // Few trials per pair (3 participants), so the null fractions vary from draw to draw.
  const auto planted = pa::testing::planted_two_groups(21, 14, 5);
  const auto trials = pa::testing::simulate_choices(planted, 3, 63, 0.05, 5);
  const double obs = observed_fraction(21, trials);
  const pa::TriangleNull a = pa::triangle_null(21, trials, obs, 50, 1234);
  const pa::TriangleNull b = pa::triangle_null(21, trials, obs, 50, 1234);
  EXPECT_EQ(a.fractions, b.fractions);
  EXPECT_EQ(a.seed, 1234u);
  EXPECT_LT(a.lo, a.hi);
  EXPECT_NE(pa::triangle_null(21, trials, obs, 50, 1235).fractions, a.fractions);
  // A longer run starts with the shorter one: one generator, drawn in order.
  const pa::TriangleNull longer = pa::triangle_null(21, trials, obs, 80, 1234);
  EXPECT_TRUE(std::equal(a.fractions.begin(), a.fractions.end(), longer.fractions.begin()));

  // The draws themselves, pinned: mt19937_64 is the same everywhere, and so must
  // be the pair taken from it (a library's uniform_int_distribution need not be).
  plm::Random rng(42);
  std::vector<int> picks;
  const std::vector<Choice> one(12, trial({0, 1, 2, 3}, 0, 1));
  for (const Choice& t : pa::random_answers(one, rng)) picks.push_back(pair_index(t));
  EXPECT_EQ(picks, (std::vector<int>{0, 2, 4, 0, 5, 2, 4, 0, 4, 1, 1, 0}));
}

TEST(TriangleNull, PairsAreUniform) {
  plm::Random rng(3);
  const std::vector<Choice> many(60000, trial({4, 7, 1, 9}, 4, 7));
  std::array<int, 6> count{};
  for (const Choice& t : pa::random_answers(many, rng)) ++count[pair_index(t)];
  // 10000 expected each, sd about 91.
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(count[k], 10000, 500) << "pair " << k;
}

TEST(TriangleNull, IgnoresTheAnswersItReplaces) {
  // The null depends on who was shown, never on what was chosen: planted and
  // random answers to the same screens give the identical null.
  const auto planted = pa::testing::planted_two_groups(21, 14, 8);
  const auto structured = pa::testing::simulate_choices(planted, 3, 63, 0.02, 8);
  plm::Random other(99);
  const auto random = pa::random_answers(structured, other);
  const auto a = pa::triangle_null(21, structured, observed_fraction(21, structured), 100, 4);
  const auto b = pa::triangle_null(21, random, observed_fraction(21, random), 100, 4);
  EXPECT_EQ(a.fractions, b.fractions);
  EXPECT_LT(a.lo, a.hi);
}

TEST(TriangleNull, NegativeControlRandomAnswersSitInsideTheirNull) {
  // A study whose answers are themselves random is one more draw from the null.
  // default21-sized (29 x 63 trials, 21 walkers): D saturates near 5/6 and every
  // triangle holds, observed and null alike.
  const auto planted = pa::testing::planted_two_groups(21, 14, 2);
  const auto full = pa::testing::simulate_choices(planted, 29, 63, 0.05, 100, /*random_choice=*/true);
  const double obs_full = observed_fraction(21, full);
  const pa::TriangleNull f = pa::triangle_null(21, full, obs_full, 200, 1);
  EXPECT_LE(f.lo, obs_full);
  EXPECT_LE(obs_full, f.hi);
  EXPECT_NEAR(f.fraction, obs_full, 0.005);
  EXPECT_GT(f.p, 0.5);
  // Sparser studies (3 participants), where the null has a spread: the observed
  // fraction lands inside the 95 % interval about 95 % of the time, p is not small.
  int inside = 0;
  double p_sum = 0;
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto trials = pa::testing::simulate_choices(planted, 3, 63, 0.05, 200 + s, /*random_choice=*/true);
    const double obs = observed_fraction(21, trials);
    const pa::TriangleNull r = pa::triangle_null(21, trials, obs, 200, s);
    EXPECT_LT(r.lo, r.hi);  // a real spread, not the observed answers replayed
    EXPECT_NEAR(r.fraction, obs, 0.02);
    inside += r.lo <= obs && obs <= r.hi;
    p_sum += r.p;
  }
  EXPECT_GE(inside, 16);
  EXPECT_GT(p_sum / 20, 0.3);
  EXPECT_LT(p_sum / 20, 0.8);
}

TEST(TriangleNull, ConsistentAnswersBreakMoreTrianglesThanRandomOnes) {
  // Observers judging Euclidean (metric) distances with little noise, default21-
  // sized: consistent answers push D towards 0 for near pairs and 1 for far ones,
  // which breaks some triangles, while random answers on the same screens break
  // none. The fraction falls below its null: no evidence for or against a metric.
  const auto planted = pa::testing::planted_two_groups(21, 14, 1);
  const auto trials = pa::testing::simulate_choices(planted, 29, 63, 0.02, 101);
  const double obs = observed_fraction(21, trials);
  const pa::TriangleNull r = pa::triangle_null(21, trials, obs, 200, 4);
  EXPECT_LT(obs, r.lo);
  EXPECT_GT(r.p, 0.95);
}

TEST(TriangleNull, NoCompleteTripleMeansNoNull) {
  // No answered trial: no triple has its three entries, the fraction is undefined.
  const std::vector<Choice> none;
  const double obs = observed_fraction(8, none);
  ASSERT_TRUE(std::isnan(obs));
  const pa::TriangleNull r = pa::triangle_null(8, none, obs, 50, 1);
  EXPECT_EQ(r.permutations, 0);
  EXPECT_TRUE(r.fractions.empty());
  EXPECT_TRUE(std::isnan(r.fraction));
  EXPECT_TRUE(std::isnan(r.lo));
  EXPECT_TRUE(std::isnan(r.p));
}
