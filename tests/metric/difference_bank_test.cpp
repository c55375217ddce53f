// The phase-group tables of metric/difference_bank.h against their definition,
// P[pair][φ][g] = (1/N) Σ_i Σ_{k∈g} F(x_k(a_i, b_{(i+φ) mod N})), evaluated here
// in double from joint_differences() and shape(), for every component and
// every shaping, over all phases and over a subset of them.
#include "metric/difference_bank.h"

#include <gtest/gtest.h>

#include <cmath>

#include "metric/components.h"
#include "metric/features.h"
#include "metric/shaping.h"
#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"

namespace {

const std::vector<plm::ShapeSpec> kShapes = {{plm::Shaping::squared},
                                            {plm::Shaping::manhattan},
                                            {plm::Shaping::sigmoid, 1.0, 0.3},
                                            {plm::Shaping::power, 0.7, 1.0}};

double definition(plm::Component c, const plm::WalkerFeatures& a, const plm::WalkerFeatures& b, int phi,
                  const std::vector<int>& group, const plm::ShapeSpec& sh) {
  const int n = a.samples;
  std::vector<double> x(a.positions[0].size());
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    plm::joint_differences(c, a, i, b, (i + phi) % n, x.data());
    for (int k : group) sum += plm::shape(sh.shaping, x[k], sh.n, sh.scale);
  }
  return sum / n;
}

TEST(DifferenceBank, TablesMatchTheDefinitionForEveryComponentAndShape) {
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const int N = 20;
  std::vector<plm::WalkerFeatures> f;
  for (int i = 0; i < 4; ++i) f.push_back(plm::compute_features(set->walkers[size_t(i) * 5], N));
  const std::vector<std::pair<int, int>> pairs = {{0, 1}, {0, 3}, {2, 1}, {3, 2}};
  const plm::WeightGroups groups = plm::mannequin_weight_groups();
  // A subset of phases too: 3 per pair, different for each pair.
  std::vector<std::vector<int>> some(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) some[p] = {int(p), int(7 + p), N - 1};
  for (auto comp : {plm::Component::angles, plm::Component::positions, plm::Component::velocities}) {
    const plm::DifferenceBank bank(f, pairs, comp, groups, 2);
    for (const auto& phases : {std::vector<std::vector<int>>{}, some}) {
      const auto tables = bank.tables(kShapes, phases);
      for (size_t s = 0; s < kShapes.size(); ++s) {
        const plm::PhaseGroupTable& T = tables[s];
        ASSERT_EQ(T.pairs, int(pairs.size()));
        ASSERT_EQ(T.phases, phases.empty() ? N : 3);
        for (int p = 0; p < T.pairs; ++p)
          for (int q = 0; q < T.phases; ++q)
            for (int g = 0; g < T.groups; ++g) {
              const int phi = phases.empty() ? q : phases[size_t(p)][size_t(q)];
              const double want = definition(comp, f[size_t(pairs[size_t(p)].first)],
                                             f[size_t(pairs[size_t(p)].second)], phi, groups.joints[size_t(g)],
                                             kShapes[s]);
              // Float differences: a relative 1e-5 (and a small floor near zero).
              ASSERT_NEAR(T.row(p, q)[g], want, 1e-5 * std::abs(want) + 1e-7)
                  << "component " << int(comp) << " shape " << s << " pair " << p << " phase " << phi << " group "
                  << g;
            }
      }
    }
  }
}

// The outer searches' kept candidates give the bank's tables bit for bit, for
// every component and shape (N = 22: the shaping's tails too), and a second
// keep() into the same memory forgets the first.
TEST(KeptDifferences, TablesEqualTheBanksBitForBitAcrossKeeps) {
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const int N = 22;
  std::vector<plm::WalkerFeatures> f;
  for (int i = 0; i < 5; ++i) f.push_back(plm::compute_features(set->walkers[size_t(i) * 4], N));
  const std::vector<std::pair<int, int>> pairs = {{0, 1}, {0, 4}, {2, 3}, {3, 1}, {4, 2}};
  std::vector<std::vector<int>> four(pairs.size()), two(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) four[p] = {int(p), int(3 * p + 1), N - 1, 11}, two[p] = {int(2 * p + 5), 0};
  const std::vector<plm::ShapeSpec> shapes = {kShapes[0], kShapes[1], kShapes[2], kShapes[3],
                                              {plm::Shaping::power, 2.6, 1.0}, {plm::Shaping::sigmoid, 1.0, 4.0}};
  for (auto comp : {plm::Component::angles, plm::Component::positions, plm::Component::velocities}) {
    const plm::DifferenceBank bank(f, pairs, comp, plm::mannequin_weight_groups(), 2);
    plm::KeptDifferences kept;
    for (const auto& phases : {four, two, four}) {
      kept.keep(bank, phases);
      const auto want = bank.tables(shapes, phases), got = kept.tables(shapes);
      for (size_t s = 0; s < shapes.size(); ++s) {
        ASSERT_EQ(got[s].phases, int(phases[0].size()));
        EXPECT_EQ(got[s].values, want[s].values) << "component " << int(comp) << " shape " << s;
      }
    }
    // Negative control: the kept phases are the ones asked for (another list differs).
    kept.keep(bank, two);
    std::vector<std::vector<int>> shifted = two;
    for (auto& ph : shifted) ph[0] = (ph[0] + 1) % N;
    EXPECT_NE(kept.tables({kShapes[1]})[0].values, bank.tables({kShapes[1]}, shifted)[0].values);
  }
}

// Negative control for the first test: the definition at a wrong phase differs,
// so a table indexed by the wrong phase would not pass.
TEST(DifferenceBank, ANeighbouringPhaseGivesOtherValues) {
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  const int N = 20;
  const auto a = plm::compute_features(set->walkers[0], N), b = plm::compute_features(set->walkers[7], N);
  const plm::DifferenceBank bank({a, b}, {{0, 1}}, plm::Component::positions, plm::mannequin_weight_groups(), 1);
  const auto T = bank.tables({{plm::Shaping::manhattan}})[0];
  const auto& thigh = plm::mannequin_weight_groups().joints[6];
  const double shifted = definition(plm::Component::positions, a, b, 1, thigh, {plm::Shaping::manhattan});
  EXPECT_GT(std::abs(T.row(0, 0)[6] - shifted), 1e-3);
}

}  // namespace
