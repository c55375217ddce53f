// Pruned alignment (metric/candidate_phases.h) against the brute-force argmin
// over every phase (predict()), on tables built to have ties and dominated
// rows, and on a real walking table, where it must also prune most phases.
#include "metric/candidate_phases.h"

#include <gtest/gtest.h>

#include <random>

#include "metric/features.h"
#include "metric/fit.h"
#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"

namespace {

// Random non-negative weights: some all zero, many sparse (as NNLS returns).
std::vector<double> random_w(std::mt19937_64& rng, int G, int k) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> w(G, 0.0);
  if (k % 50 == 0) return w;
  for (double& x : w) x = u(rng) < 0.4 ? 0.0 : u(rng);
  return w;
}

void expect_same_alignment_as_brute_force(const plm::PhaseGroupTable& P, int trials) {
  const plm::CandidatePhases C = plm::candidate_phases(P, 2);
  std::vector<int> rows;
  for (int p = 0; p < P.pairs; ++p) rows.push_back(p);
  std::mt19937_64 rng(11);
  std::vector<int> phase(P.pairs);
  for (int k = 0; k < trials; ++k) {
    const auto w = random_w(rng, P.groups, k);
    plm::align(C, rows, w, phase);
    for (int p = 0; p < P.pairs; ++p) {
      int want = -1;
      plm::predict(P, p, w, 0.0, &want);
      ASSERT_EQ(phase[p], want) << "pair " << p << ", weights " << k;
    }
  }
}

TEST(CandidatePhases, AlignmentEqualsBruteForceWithTiesAndDuplicateRows) {
  plm::PhaseGroupTable P;
  P.pairs = 40, P.phases = 30, P.groups = 4;
  P.values.resize(size_t(P.pairs) * P.phases * P.groups);
  std::mt19937_64 rng(3);
  // Coarse values (0.0, 0.5, ... 2.0) make equal entries and equal rows common.
  std::uniform_int_distribution<int> level(0, 4);
  for (double& v : P.values) v = 0.5 * level(rng);
  for (int p = 0; p < P.pairs; p += 3)  // some pairs with a row repeated at a later phase
    std::copy(P.row(p, 2), P.row(p, 2) + P.groups, P.values.begin() + std::ptrdiff_t((size_t(p) * P.phases + 7) * P.groups));
  expect_same_alignment_as_brute_force(P, 500);
}

TEST(CandidatePhases, RealWalksKeepFewPhasesAndAlignExactly) {
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const int N = 48;
  std::vector<plm::WalkerFeatures> f;
  for (const auto& w : set->walkers) f.push_back(plm::compute_features(w, N));
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < int(f.size()); ++a)
    for (int b = a + 1; b < int(f.size()); ++b) pairs.emplace_back(a, b);
  plm::DifferenceBank bank(f, pairs, plm::Component::positions, plm::mannequin_weight_groups(), 2);
  const plm::PhaseGroupTable P = bank.tables({{plm::Shaping::manhattan}})[0];
  const plm::CandidatePhases C = plm::candidate_phases(P, 2);
  size_t kept = 0;
  for (int p = 0; p < P.pairs; ++p) {
    EXPECT_GE(C.count(p), 1u);
    EXPECT_EQ(C.phase[C.begin[p]], 0) << "phase 0 is always a candidate";
    kept += C.count(p);
  }
  const double mean = double(kept) / P.pairs;
  std::printf("candidate phases per pair: %.1f of %d\n", mean, N);
  EXPECT_LT(mean, N / 4.0);  // the point of pruning: most phases can never win
  expect_same_alignment_as_brute_force(P, 200);
}

}  // namespace
