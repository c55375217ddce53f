// The analysis maths on planted truths, each with a negative control.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/correlation.h"
#include "analysis/difference_matrix.h"
#include "analysis/kmeans.h"
#include "analysis/mds.h"
#include "analysis/pca.h"
#include "analysis/reliability.h"
#include "analysis/triangle_inequality.h"
#include "sim_study.h"

namespace pa = plm::analysis;
using pa::Choice;

namespace {

using plm::analysis::testing::trial;

std::vector<std::string> group_labels(int n, int group_a) {
  std::vector<std::string> l(n);
  for (int i = 0; i < n; ++i) l[i] = i < group_a ? "a" : "b";
  return l;
}

// A symmetric matrix with uniform random off-diagonal entries: no structure.
Eigen::MatrixXd random_matrix(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.2, 1.0);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) d(i, j) = d(j, i) = u(rng);
  return d;
}

}  // namespace

TEST(DifferenceMatrix, HandCountedSmallCase) {
  // 5 walkers, three trials over walkers 0..3 only: walker 4 is never shown.
  const std::vector<Choice> trials = {trial({0, 1, 2, 3}, 0, 1), trial({3, 2, 1, 0}, 1, 0),
                                      trial({2, 0, 3, 1}, 2, 3)};
  const pa::PairCounts c = pa::count_pairs(5, trials);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      if (a != b) {
        EXPECT_EQ(c.shown(a, b), 3) << a << "," << b;
      }
  EXPECT_EQ(c.chosen(0, 1), 2);
  EXPECT_EQ(c.chosen(1, 0), 2);
  EXPECT_EQ(c.chosen(2, 3), 1);
  EXPECT_EQ(c.chosen(0, 2), 0);
  EXPECT_EQ(c.chosen.sum(), 2 * 3);
  const Eigen::MatrixXd D = pa::difference_from_counts(c);
  EXPECT_DOUBLE_EQ(D(0, 1), 1.0 - 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(D(2, 3), 1.0 - 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(D(0, 3), 1.0);
  EXPECT_DOUBLE_EQ(D(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(D(4, 4), 0.0);
  for (int a = 0; a < 4; ++a) {
    EXPECT_TRUE(std::isnan(D(a, 4)));  // never shown: missing, not 0 or 1
    EXPECT_TRUE(std::isnan(D(4, a)));
  }
  const pa::Coverage cov = pa::pair_coverage(c);
  EXPECT_EQ(cov.pairs, 10);
  EXPECT_EQ(cov.missing, 4);
  EXPECT_EQ(cov.min_shown, 0);
  EXPECT_EQ(cov.max_shown, 3);
  EXPECT_DOUBLE_EQ(cov.median_shown, 3.0);
}

TEST(TriangleInequality, FindsExactlyThePlantedViolation) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(6, 6, 0.6);
  D.diagonal().setZero();
  D(0, 1) = D(1, 0) = 1.0;
  D(0, 2) = D(2, 0) = 0.2;
  D(1, 2) = D(2, 1) = 0.3;
  const pa::TriangleReport r = pa::check_triangle_inequality(D);
  EXPECT_EQ(r.total, 3 * 20);  // C(6,3) triples, three inequalities each
  EXPECT_EQ(r.satisfied, r.total - 1);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].a, 0);
  EXPECT_EQ(r.failures[0].b, 1);
  EXPECT_EQ(r.failures[0].c, 2);
  EXPECT_NEAR(r.failures[0].violation, 0.5, 1e-12);
  // Negative control: the same matrix without the plant has no failure.
  D(0, 1) = D(1, 0) = 0.5;
  EXPECT_TRUE(pa::check_triangle_inequality(D).failures.empty());
}

TEST(TriangleInequality, SkipsTriplesWithMissingEntries) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(4, 4, 0.5);
  D.diagonal().setZero();
  D(0, 1) = D(1, 0) = std::nan("");
  const pa::TriangleReport r = pa::check_triangle_inequality(D);
  EXPECT_EQ(r.total, 3 * 2);  // only {0,2,3} and {1,2,3}
  EXPECT_EQ(r.satisfied, 6);
  EXPECT_DOUBLE_EQ(r.fraction, 1.0);
}

TEST(PcaKMeans, RecoverPlantedGroupsAndDividingLine) {
  const int n = 21, ga = 7;
  const Eigen::MatrixXd D = pa::testing::planted_two_groups(n, ga, 11);
  const pa::PcaResult p = pa::pca_rows(D);
  ASSERT_EQ(p.order.size(), 21u);
  EXPECT_GT(p.explained_variance(0), 0.5);
  EXPECT_NEAR(p.explained_variance.sum(), 1.0, 1e-9);
  // The first component separates the groups: one group occupies one end.
  bool a_first = p.order[0] < ga;
  for (int r = 0; r < n; ++r) {
    const bool in_a = p.order[r] < ga;
    EXPECT_EQ(in_a, a_first ? r < ga : r >= n - ga) << "rank " << r;
  }
  // Sign convention: largest absolute loading positive.
  Eigen::Index k;
  p.loadings.col(0).cwiseAbs().maxCoeff(&k);
  EXPECT_GT(p.loadings(k, 0), 0);

  pa::KMeansResult km = pa::kmeans(D, 2, 42, 20);
  pa::order_clusters_by_axis(km, p.scores.col(0));
  EXPECT_EQ(km.seed, 42u);
  const pa::LabelAgreement ag = pa::label_agreement(km.labels, group_labels(n, ga));
  ASSERT_TRUE(ag.available);
  EXPECT_EQ(ag.agreeing, n);
  EXPECT_TRUE(ag.misplaced.empty());
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(km.membership.row(i).sum(), 1.0, 1e-12);
    EXPECT_GT(km.membership(i, km.labels[i]), 0.5);
  }
  const pa::MembershipCrossing x = pa::membership_crossing(km, p.scores.col(0), p.order);
  ASSERT_TRUE(x.found);
  EXPECT_EQ(x.after_rank, a_first ? ga - 1 : n - ga - 1);
  EXPECT_GT(x.position, p.scores(p.order[x.after_rank], 0));
  EXPECT_LT(x.position, p.scores(p.order[x.after_rank + 1], 0));
}

TEST(PcaKMeans, MisplacedWalkersAreNamed) {
  const int n = 21, ga = 7;
  const Eigen::MatrixXd D = pa::testing::planted_two_groups(n, ga, 11);
  pa::KMeansResult km = pa::kmeans(D, 2, 1, 20);
  std::vector<std::string> labels = group_labels(n, ga);
  std::swap(labels[0], labels[20]);  // two walkers carry the wrong label
  const pa::LabelAgreement ag = pa::label_agreement(km.labels, labels);
  EXPECT_EQ(ag.agreeing, n - 2);
  EXPECT_EQ(ag.misplaced, (std::vector<int>{0, 20}));
}

TEST(PcaKMeans, NegativeControlRandomMatrixAgreesAtChance) {
  const int n = 21, ga = 7;
  double mean = 0;
  const int reps = 40;
  for (int s = 0; s < reps; ++s) {
    const Eigen::MatrixXd D = random_matrix(n, 100 + s);
    const pa::KMeansResult km = pa::kmeans(D, 2, s, 20);
    mean += pa::label_agreement(km.labels, group_labels(n, ga)).fraction / reps;
  }
  // Best-of-two assignment has a chance level above 1/2; far below the planted 1.0.
  EXPECT_LT(mean, 0.8);
}

TEST(KMeans, SameSeedSameResult) {
  const Eigen::MatrixXd D = random_matrix(15, 3);
  const auto a = pa::kmeans(D, 2, 9, 25), b = pa::kmeans(D, 2, 9, 25);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_DOUBLE_EQ(a.inertia, b.inertia);
  EXPECT_EQ(a.restarts, 25);
}

TEST(Reliability, LowNoiseStudyIsReliable) {
  const Eigen::MatrixXd planted = pa::testing::planted_two_groups(21, 7, 5);
  const auto trials = pa::testing::simulate_choices(planted, 29, 63, 0.03, 17);
  const auto pp = pa::counts_per_participant(21, 29, trials);
  const pa::SplitHalf s = pa::split_half_reliability(pp, 300, 1);
  ASSERT_TRUE(s.available);
  EXPECT_GT(s.spearman_brown, 0.9);
  EXPECT_GE(s.spearman_brown, s.r);
  const auto ag = pa::participant_agreement(21, 29, trials);
  for (const auto& a : ag) EXPECT_GT(a.top_pair, 0.5);
}

TEST(Reliability, NegativeControlShuffledResponsesAreNotReliable) {
  const Eigen::MatrixXd planted = pa::testing::planted_two_groups(21, 7, 5);
  const auto trials = pa::testing::simulate_choices(planted, 29, 63, 0.03, 17, /*random_choice=*/true);
  const auto pp = pa::counts_per_participant(21, 29, trials);
  const pa::SplitHalf s = pa::split_half_reliability(pp, 300, 1);
  ASSERT_TRUE(s.available);
  EXPECT_LT(std::abs(s.spearman_brown), 0.3);
  double mean_top = 0;
  const auto ag = pa::participant_agreement(21, 29, trials);
  for (const auto& a : ag) mean_top += a.top_pair / ag.size();
  EXPECT_NEAR(mean_top, 1.0 / 6.0, 0.06);
}

TEST(Reliability, BootstrapIntervalsBracketTheEstimate) {
  const Eigen::MatrixXd planted = pa::testing::planted_two_groups(10, 4, 5);
  const auto trials = pa::testing::simulate_choices(planted, 20, 63, 0.1, 3);
  const auto pp = pa::counts_per_participant(10, 20, trials);
  const Eigen::MatrixXd D = pa::difference_from_counts(pa::count_pairs(10, trials));
  const pa::BootstrapCi ci = pa::bootstrap_ci(pp, 400, 2);
  int inside = 0, cells = 0;
  for (int a = 0; a < 10; ++a)
    for (int b = a + 1; b < 10; ++b) {
      ++cells;
      EXPECT_LE(ci.lo(a, b), ci.hi(a, b));
      inside += ci.lo(a, b) <= D(a, b) + 1e-12 && D(a, b) <= ci.hi(a, b) + 1e-12;
    }
  EXPECT_EQ(inside, cells);
  EXPECT_GT((ci.hi - ci.lo).maxCoeff(), 0.0);
}

TEST(Mds, EuclideanInputIsRecovered) {
  Eigen::MatrixXd pts(5, 2);
  pts << 0, 0, 1, 0, 0, 1, 1, 1, 0.5, 2;
  Eigen::MatrixXd D(5, 5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) D(i, j) = (pts.row(i) - pts.row(j)).norm();
  const pa::MdsResult m = pa::classical_mds(D);
  EXPECT_LT(m.negative_share, 1e-9);
  EXPECT_NEAR(m.explained_2d, 1.0, 1e-9);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) EXPECT_NEAR((m.coords.row(i) - m.coords.row(j)).norm(), D(i, j), 1e-9);
  // Negative control: a matrix violating the triangle inequality is not Euclidean.
  D(0, 3) = D(3, 0) = 5.0;
  EXPECT_GT(pa::classical_mds(D).negative_share, 0.01);
}

TEST(Correlation, PearsonAndSpearmanBrown) {
  Eigen::MatrixXd A(3, 3), B(3, 3);
  A << 0, 1, 2, 1, 0, 3, 2, 3, 0;
  B = 2 * A;
  EXPECT_NEAR(pa::pearson_upper(A, B), 1.0, 1e-12);
  EXPECT_NEAR(pa::pearson_upper(A, -B), -1.0, 1e-12);
  EXPECT_NEAR(pa::spearman_brown(0.5), 2.0 / 3.0, 1e-12);
  B(0, 1) = std::nan("");
  EXPECT_TRUE(std::isnan(pa::pearson_upper(A, B)));  // two pairs left: undefined
}
