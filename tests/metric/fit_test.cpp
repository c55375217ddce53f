// Planted truth: matrices made from known metrics on default21 are fitted back;
// a shuffled matrix (negative control) must fit clearly worse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "metric/features.h"
#include "metric/fit_table.h"
#include "metric/metric.h"
#include "stimuli/procedural_walker.h"

namespace {

constexpr int kSamples = 32;  // N per cycle; small to keep the suite fast

struct Planted {
  plm::StimulusSet set;
  std::vector<plm::WalkerFeatures> features;
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> target;
};

// default21 and the clip distances of every pair under `m` (computed by Metric, an
// independent path from the fit's precomputed tables).
Planted plant(const plm::Metric& m, double noise = 0.0, uint64_t seed = 5) {
  Planted p;
  auto set = plm::builtin_stimulus_set("default21");
  EXPECT_TRUE(set.ok());
  p.set = std::move(set.value());
  for (const auto& w : p.set.walkers) p.features.push_back(plm::compute_features(w, kSamples));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise > 0 ? noise : 1.0);
  const int W = static_cast<int>(p.features.size());
  for (int a = 0; a < W; ++a)
    for (int b = a + 1; b < W; ++b) {
      p.pairs.emplace_back(a, b);
      p.target.push_back(m.calibrated(m.clip_distance(p.features[a], p.features[b])) + (noise > 0 ? n(rng) : 0.0));
    }
  return p;
}

plm::Metric planted_metric(plm::Component comp, plm::Shaping sh, std::vector<double> w, double c, double n = 1.0) {
  plm::Metric m;
  m.samples_per_cycle = kSamples;
  m.calibration_c = c;
  m.terms = {{comp, sh, n, 1.0, std::move(w)}};
  return m;
}

plm::TableOptions fit_table_options(const std::string& cell, plm::FitMethod method = plm::FitMethod::exact, int starts = 50) {
  plm::TableOptions o;
  o.samples = kSamples;
  o.cells = {cell};
  o.cross_validate = false;
  o.bootstrap = 0;
  o.fit.starts = starts;
  o.fit.method = method;
  o.fit.seed = 3;
  return o;
}

const std::vector<double> kTrueW = {0.0, 0.0, 0.0, 0.5, 2.0, 0.0, 1.0, 0.6, 0.0};  // upperarm, forearm, thigh, calf

TEST(PlantedTruth, ExactMatrixIsFittedBackExactly) {
  const plm::Metric m = planted_metric(plm::Component::positions, plm::Shaping::manhattan, kTrueW, 0.1);
  const Planted p = plant(m);
  const auto t = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(),
                                fit_table_options("positions-manhattan"));
  ASSERT_EQ(t.cells.size(), 1u);
  const auto& c = t.cells[0];
  // Tolerance: 1e-6 absolute on every weight and c (exact data, exact alignment).
  for (int g = 0; g < 9; ++g) EXPECT_NEAR(c.w[g], kTrueW[g], 1e-6) << plm::mannequin_weight_groups().names[g];
  EXPECT_NEAR(c.c, 0.1, 1e-6);
  EXPECT_LT(c.difference, 1e-6);
  EXPECT_GT(c.pearson, 0.999999);
}

TEST(PlantedTruth, NoisyMatrixRecoversWeightsAndShuffledControlFitsFarWorse) {
  const plm::Metric m = planted_metric(plm::Component::positions, plm::Shaping::manhattan, kTrueW, 0.1);
  // Noise of 5 % of the planted differences' spread.
  const Planted exact = plant(m);
  double mean = 0, sd = 0;
  for (double v : exact.target) mean += v / exact.target.size();
  for (double v : exact.target) sd += (v - mean) * (v - mean) / exact.target.size();
  const double sigma = 0.05 * std::sqrt(sd);
  const Planted p = plant(m, sigma);
  const auto t = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(),
                                fit_table_options("positions-manhattan"));
  const auto& c = t.cells[0];
  // Tolerance: every group within 0.35 of the true weight (the largest is 2.0; head and
  // pelvis positions are partly collinear with the legs', so noise moves weight between them).
  for (int g = 0; g < 9; ++g)
    EXPECT_NEAR(c.w[g], kTrueW[g], 0.35) << plm::mannequin_weight_groups().names[g] << " sigma " << sigma;
  // The fitted model reproduces the noise-free planted distances far better than the noise level.
  double err = 0;
  for (size_t k = 0; k < exact.target.size(); ++k)
    err += (c.predicted[k] - exact.target[k]) * (c.predicted[k] - exact.target[k]) / exact.target.size();
  EXPECT_LT(std::sqrt(err), 0.5 * sigma);
  // The residual is the noise: RMSE close to σ.
  EXPECT_LT(c.rmse, 1.3 * sigma);

  // Negative control: permute the walker labels of the perceptual matrix.
  const int W = 21;
  std::vector<int> perm(W);
  for (int i = 0; i < W; ++i) perm[i] = i;
  std::mt19937 rng(17);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::vector<double>> D(W, std::vector<double>(W, 0.0));
  for (size_t k = 0; k < p.pairs.size(); ++k)
    D[p.pairs[k].first][p.pairs[k].second] = D[p.pairs[k].second][p.pairs[k].first] = p.target[k];
  std::vector<double> shuffled;
  for (const auto& [a, b] : p.pairs) shuffled.push_back(D[perm[a]][perm[b]]);
  const auto ts = plm::fit_table(p.features, p.pairs, shuffled, plm::mannequin_weight_groups(),
                                 fit_table_options("positions-manhattan"));
  std::printf("negative control: planted difference %.4f, shuffled %.4f (%.1fx)\n", c.difference,
              ts.cells[0].difference, ts.cells[0].difference / c.difference);
  // Stated margin: the shuffled matrix's residual is at least 3× the planted fit's.
  EXPECT_GT(ts.cells[0].difference, 3.0 * c.difference)
      << "planted " << c.difference << " shuffled " << ts.cells[0].difference;
}

TEST(PlantedTruth, GradientDescentAgreesWithAlternatingNnls) {
  const std::vector<double> w = {0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.8, 0.0, 0.0};
  const plm::Metric m = planted_metric(plm::Component::angles, plm::Shaping::manhattan, w, 0.05);
  const Planted p = plant(m);
  const auto ex = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(),
                                 fit_table_options("angles-manhattan"));
  const auto gd = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(),
                                 fit_table_options("angles-manhattan", plm::FitMethod::gd, 30));
  double sd = 0, mean = 0;
  for (double v : p.target) mean += v / p.target.size();
  for (double v : p.target) sd += (v - mean) * (v - mean);
  sd = std::sqrt(sd);
  EXPECT_LT(ex.cells[0].difference, 1e-6);
  // gd reaches a residual below 5 % of the intercept-only model's and the same weights within 0.2
  // (the largest weight is 1.0; gd stops short of the exact optimum).
  EXPECT_LT(gd.cells[0].difference, 0.05 * sd);
  for (int g = 0; g < 9; ++g) EXPECT_NEAR(gd.cells[0].w[g], ex.cells[0].w[g], 0.2) << g;
}

TEST(PlantedTruth, PowerExponentIsFoundByTheOuterSearch) {
  const std::vector<double> w = {0.0, 0.5, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0};
  const plm::Metric m = planted_metric(plm::Component::angles, plm::Shaping::power, w, 0.0, 0.5);
  const Planted p = plant(m);
  const auto t = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(),
                                fit_table_options("angles-power", plm::FitMethod::exact, 30));
  EXPECT_NEAR(t.cells[0].n, 0.5, 0.02);
  // Float storage of log x bounds the residual away from exact zero.
  EXPECT_LT(t.cells[0].rmse, 1e-3);
}

TEST(Table, EveryCellOnASmallSetWithCrossValidationAndBootstrap) {
  const plm::Metric m = planted_metric(plm::Component::velocities, plm::Shaping::sigmoid,
                                       {0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0}, 0.0);
  Planted p = plant(m, 0.02);
  plm::TableOptions o;
  o.samples = kSamples;
  o.fit.starts = 20;
  o.bootstrap = 20;
  o.bootstrap_all = false;  // every cell's intervals: PlmFitCli.FitsTheTableWritesFilesAndCompares
  const auto t = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(), o);
  ASSERT_EQ(t.cells.size(), 20u);
  for (const auto& c : t.cells) {
    EXPECT_TRUE(std::isfinite(c.difference)) << c.name;
    EXPECT_GE(c.cv_rmse, c.rmse * 0.9) << c.name << ": held-out error should not beat the in-sample fit by much";
    for (double w : c.w) EXPECT_GE(w, 0.0) << c.name;
  }
  // The planted component wins over the angles-only cells with the same shaping.
  auto cell = [&](const std::string& n) {
    for (const auto& c : t.cells)
      if (c.name == n) return c;
    return plm::FitCell{};
  };
  EXPECT_LT(cell("velocities-sigmoid").difference, cell("angles-sigmoid").difference);
  EXPECT_EQ(t.cells[t.best].w_interval.size(), t.cells[t.best].w.size());
  // Each cell's metric file reproduces its predictions through Metric::clip_distance.
  const int best = t.best;
  const plm::Metric fitted = t.metric(best);
  for (int k : {0, 57, 133})
    EXPECT_NEAR(fitted.calibrated(fitted.clip_distance(p.features[p.pairs[k].first], p.features[p.pairs[k].second])),
                t.cells[best].predicted[k], 2e-4);
}

// Every cell's metric file is a metric: d(a, a) = 0 and d >= 0, whatever its
// calibration c (negative in several cells of a real table).
TEST(Table, EveryFittedMetricGivesZeroSelfDistanceAndNoNegativeDistance) {
  const plm::Metric m = planted_metric(plm::Component::angles, plm::Shaping::manhattan,
                                       {0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.8, 0.0, 0.0}, -0.4);
  Planted p = plant(m, 0.02);
  plm::TableOptions o;
  o.samples = kSamples;
  o.fit.starts = 10;
  o.bootstrap = 0;
  o.cross_validate = false;
  const auto t = plm::fit_table(p.features, p.pairs, p.target, plm::mannequin_weight_groups(), o);
  bool negative_c = false;
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const plm::Metric fitted = t.metric(static_cast<int>(i));
    negative_c = negative_c || fitted.calibration_c < 0;
    for (int a : {0, 7, 20}) EXPECT_EQ(fitted.clip_distance(p.features[a], p.features[a]), 0.0) << t.cells[i].name;
    EXPECT_GE(fitted.clip_distance(p.features[0], p.features[14]), 0.0) << t.cells[i].name;
  }
  EXPECT_TRUE(negative_c) << "the planted c of -0.4 should come back as a negative calibration somewhere";
}

// The hand's rotation is the same function of phase for every default21
// walker: its angle column is resampling residue and is left out with a note,
// so the fit does not move with N.
TEST(Table, GroupsWithoutDifferenceAreLeftOutAndTheFitIsStableAcrossN) {
  const plm::Metric m = planted_metric(plm::Component::angles, plm::Shaping::manhattan,
                                       {0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.8, 0.0, 0.0}, 0.1);
  std::vector<std::vector<double>> ws;
  for (int n : {24, 48}) {
    auto set = plm::builtin_stimulus_set("default21");
    ASSERT_TRUE(set.ok());
    std::vector<plm::WalkerFeatures> f;
    for (const auto& w : set->walkers) f.push_back(plm::compute_features(w, n));
    plm::Metric mn = m;
    mn.samples_per_cycle = n;
    std::vector<std::pair<int, int>> pairs;
    std::vector<double> target;
    for (int a = 0; a < 21; ++a)
      for (int b = a + 1; b < 21; ++b) pairs.emplace_back(a, b), target.push_back(mn.calibrated(mn.clip_distance(f[a], f[b])));
    plm::TableOptions o = fit_table_options("angles-manhattan");
    o.samples = n;
    const auto t = plm::fit_table(f, pairs, target, plm::mannequin_weight_groups(), o);
    ASSERT_EQ(t.cells[0].excluded.size(), 9u);
    EXPECT_TRUE(t.cells[0].excluded[5]) << "hand";
    for (int g = 0; g < 9; ++g)
      if (g != 5) {
        EXPECT_FALSE(t.cells[0].excluded[g]) << g;
      }
    ASSERT_FALSE(t.notes.empty());
    EXPECT_NE(t.notes[0].find("hand"), std::string::npos);
    EXPECT_EQ(t.cells[0].w[5], 0.0);
    ws.push_back(t.cells[0].w);
  }
  for (int g = 0; g < 9; ++g) EXPECT_NEAR(ws[0][g], ws[1][g], 0.05) << g;
}

}  // namespace
