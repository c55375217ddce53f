// The choice model: derivatives against finite differences, the fixed-alignment
// solver against a KKT check from many starts, and planted truths on default21
// fitted back from simulated choices, with a shuffled-answer negative control.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "metric/cell_tables.h"
#include "metric/choice_fit.h"
#include "metric/features.h"
#include "metric/fit_table.h"
#include "metric/stats.h"
#include "stimuli/procedural_walker.h"

namespace {

constexpr int kChoiceSamples = 32;  // N per cycle; small to keep the suite fast

double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0); }
int below(std::mt19937_64& g, int n) { return std::min(n - 1, static_cast<int>(unit(g) * n)); }

struct World {
  plm::StimulusSet set;
  std::vector<plm::WalkerFeatures> features;
  std::vector<double> truth;  // #W·#W clip distances of the planted metric (Metric's own path)
};

World world(const plm::Metric& m) {
  World w;
  auto set = plm::builtin_stimulus_set("default21");
  EXPECT_TRUE(set.ok());
  w.set = std::move(set.value());
  for (const auto& x : w.set.walkers) w.features.push_back(plm::compute_features(x, kChoiceSamples));
  const int W = static_cast<int>(w.features.size());
  w.truth.assign(W * W, 0.0);
  for (int a = 0; a < W; ++a)
    for (int b = a + 1; b < W; ++b) w.truth[a * W + b] = w.truth[b * W + a] = m.clip_distance(w.features[a], w.features[b]);
  return w;
}

plm::Metric planted(std::vector<double> weights) {
  plm::Metric m;
  m.samples_per_cycle = kChoiceSamples;
  m.terms = {{plm::Component::angles, plm::Shaping::manhattan, 1.0, 1.0, std::move(weights)}};
  return m;
}

// Truth of the e2e test: forearm 1.0, thigh 0.6.
const std::vector<double> kTruth = {0, 0, 0, 0, 1.0, 0, 0.6, 0, 0};

// A study: `participants` × 63 trials of four random distinct walkers, each
// answered by the softmax of −truth/temperature (truth scaled to unit mean), or
// at random when `random_answers`.
plm::ChoiceTrials simulate(const World& w, int participants, double temperature, bool random_answers, uint64_t seed) {
  const int W = static_cast<int>(w.features.size());
  double mean = 0;
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) mean += a == b ? 0.0 : w.truth[a * W + b] / (W * (W - 1));
  plm::ChoiceTrials t;
  t.walkers = w.set.ids();
  std::mt19937_64 rng(seed);
  for (int i = 0; i < participants; ++i) {
    t.participants.push_back("P" + std::to_string(i));
    for (int k = 0; k < 63; ++k) {
      plm::ChoiceTrial trial;
      trial.participant = i;
      for (int s = 0; s < 4; ++s) {
        int x;
        do x = below(rng, W);
        while (std::find(trial.walkers.begin(), trial.walkers.begin() + s, x) != trial.walkers.begin() + s);
        trial.walkers[s] = x;
      }
      double p[6], z = 0;
      for (int j = 0; j < 6; ++j) {
        const int a = trial.walkers[plm::kTrialPairs[j][0]], b = trial.walkers[plm::kTrialPairs[j][1]];
        z += p[j] = std::exp(-w.truth[a * W + b] / mean / temperature);
      }
      double u = unit(rng) * z;
      trial.chosen = 5;
      for (int j = 0; j < 6; ++j)
        if ((u -= p[j]) < 0) {
          trial.chosen = j;
          break;
        }
      if (random_answers) trial.chosen = below(rng, 6);
      t.trials.push_back(trial);
    }
  }
  return t;
}

plm::TableOptions choice_table_options(bool cv) {
  plm::TableOptions o;
  o.samples = kChoiceSamples;
  o.cells = {"angles-manhattan"};
  o.cross_validate = cv;
  o.bootstrap = 0;
  o.choice.starts = 100;
  o.choice.seed = 3;
  return o;
}

// Standardised shares of the planted metric on the same walkers.
std::vector<double> truth_shares(const World& w, const plm::Metric& m) { return plm::standardised_weights(m, w.features); }

double max_share_error(const std::vector<double>& fitted, const std::vector<double>& truth) {
  double e = 0;
  for (size_t g = 0; g < truth.size(); ++g) e = std::max(e, std::abs(fitted[g] - truth[g]));
  return e;
}

double spearman_to_truth(const World& w, const plm::FitTable& t) {
  const int W = static_cast<int>(w.features.size());
  std::vector<double> truth;
  for (const auto& [a, b] : t.pairs) truth.push_back(w.truth[a * W + b]);
  return plm::spearman(t.cells[0].distance, truth);
}

// A fixed alignment's problem: the angles-manhattan table with every pair at
// its truth phase, and simulated choices.
struct FixedProblem {
  plm::PhaseGroupTable table;
  Eigen::MatrixXd X;
  std::vector<plm::ChoiceRow> rows;
};

FixedProblem fixed_problem(const World& w, const plm::ChoiceTrials& trials) {
  FixedProblem f;
  const plm::PairCounts counts = plm::count_pairs(trials);
  std::vector<plm::FitCell> cells = plm::select_cells({"angles-manhattan"});
  plm::CellTables ct(w.features, counts.pairs, plm::mannequin_weight_groups(), cells, 2);
  f.table = ct.table(cells[0], 1.0, {1.0});
  std::vector<int> phase;
  plm::model_distances(f.table, kTruth, &phase);
  f.X.resize(f.table.pairs, f.table.groups);
  for (int p = 0; p < f.table.pairs; ++p)
    for (int g = 0; g < f.table.groups; ++g) f.X(p, g) = f.table.row(p, phase[p])[g];
  const int W = static_cast<int>(trials.walkers.size());
  std::map<int, int> index;
  for (size_t p = 0; p < counts.pairs.size(); ++p) index[counts.pairs[p].first * W + counts.pairs[p].second] = p;
  for (const auto& t : trials.trials) {
    plm::ChoiceRow r;
    for (int j = 0; j < 6; ++j) {
      const int a = t.walkers[plm::kTrialPairs[j][0]], b = t.walkers[plm::kTrialPairs[j][1]];
      r.pair[j] = index[std::min(a, b) * W + std::max(a, b)];
    }
    r.chosen = t.chosen;
    f.rows.push_back(r);
  }
  return f;
}

double nll_at(const FixedProblem& f, const Eigen::VectorXd& w, double lapse) {
  plm::ChoiceProblem pb;
  pb.table = &f.table;
  pb.rows = &f.rows;
  const Eigen::VectorXd d = f.X * w;
  return plm::choice_nll(pb, std::vector<double>(d.data(), d.data() + d.size()), lapse);
}

TEST(ChoiceFit, GradientMatchesFiniteDifferences) {
  const World w = world(planted(kTruth));
  const FixedProblem f = fixed_problem(w, simulate(w, 5, 0.1, false, 11));
  plm::ChoiceProblem pb;
  pb.table = &f.table;
  pb.rows = &f.rows;
  Eigen::VectorXd w0(9);
  w0 << 0.5, 1.0, 0.2, 2.0, 8.0, 0.0, 5.0, 1.0, 0.3;
  // No iterations: value and gradient at the start, away from the optimum.
  const plm::FixedChoiceFit r = plm::fit_choice_fixed(f.X, pb, w0, 0.1, true, 0.5, 0);
  EXPECT_NEAR(r.nll, nll_at(f, w0, 0.1), 1e-9 * r.nll);
  for (int g = 0; g < 9; ++g) {
    if (g == 5) continue;  // hand: a zero column (flat group), its weight at the bound
    Eigen::VectorXd e = Eigen::VectorXd::Zero(9);
    const double h = 1e-6 * std::max(1.0, r.w[g]);
    e[g] = h;
    const double fd = (nll_at(f, r.w + e, r.lapse) - nll_at(f, r.w - e, r.lapse)) / (2 * h);
    EXPECT_NEAR(r.gradient[g], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "group " << g;
  }
  const double hl = 1e-6;
  const double fdl = (nll_at(f, r.w, r.lapse + hl) - nll_at(f, r.w, r.lapse - hl)) / (2 * hl);
  EXPECT_NEAR(r.lapse_gradient, fdl, 1e-4 * std::max(1.0, std::abs(fdl)));
}

// Convexity: from 100 random starts at one alignment (λ = 0, where the NLL is
// convex) every start reaches the same optimum and satisfies the KKT
// conditions; with λ fitted too, all starts agree.
TEST(ChoiceFit, EveryStartReachesTheSameOptimumAndSatisfiesKkt) {
  const World w = world(planted(kTruth));
  const FixedProblem f = fixed_problem(w, simulate(w, 29, 0.1, false, 12));
  plm::ChoiceProblem pb;
  pb.table = &f.table;
  pb.rows = &f.rows;
  pb.excluded.assign(9, false);
  pb.excluded[5] = true;  // the hand's column is zero here (flat group)
  for (bool fit_lapse : {false, true}) {
    std::mt19937_64 rng(99);
    std::vector<plm::FixedChoiceFit> fits;
    for (int s = 0; s < 100; ++s) {
      Eigen::VectorXd w0(9);
      for (int g = 0; g < 9; ++g) w0[g] = unit(rng) < 0.3 ? 0.0 : 30.0 * unit(rng);
      fits.push_back(plm::fit_choice_fixed(f.X, pb, w0, fit_lapse ? 0.3 * unit(rng) : 0.0, fit_lapse, 0.5));
    }
    const plm::FixedChoiceFit& ref = fits[0];
    const double scale = ref.w.cwiseAbs().maxCoeff();
    for (const auto& r : fits) {
      EXPECT_NEAR(r.nll, ref.nll, 1e-9 * ref.nll);
      EXPECT_LE((r.w - ref.w).cwiseAbs().maxCoeff(), 1e-6 * scale);
      EXPECT_NEAR(r.lapse, ref.lapse, 1e-6);
      // KKT: w ≥ 0, ∂NLL/∂w ≥ 0 where w = 0 and = 0 where w > 0.
      const double tol = 1e-6 * f.rows.size();
      for (int g = 0; g < 9; ++g) {
        if (g == 5) continue;
        EXPECT_GE(r.w[g], 0.0);
        EXPECT_GE(r.gradient[g], -tol) << "group " << g;
        if (r.w[g] > 1e-9 * scale) {
          EXPECT_NEAR(r.gradient[g], 0.0, tol) << "group " << g;
        }
      }
    }
    std::cout << (fit_lapse ? "lapse fitted" : "lapse 0") << ": NLL " << ref.nll << ", forearm " << ref.w[4]
              << ", thigh " << ref.w[6] << ", lapse " << ref.lapse << "\n";
  }
}

TEST(ChoiceFit, PlantedTruthIsRecovered) {
  const plm::Metric m = planted(kTruth);
  const World w = world(m);
  const plm::ChoiceTrials trials = simulate(w, 29, 0.1, false, 21);
  const plm::FitTable t = plm::fit_choice_table(w.features, trials, plm::mannequin_weight_groups(), choice_table_options(true));
  const auto truth = truth_shares(w, m);
  const double err = max_share_error(t.cells[0].standardised, truth);
  const double rho = spearman_to_truth(w, t);
  std::cout << "choice: max standardised error " << err << ", spearman " << rho << ", CV NLL/trial "
            << t.cells[0].cv_nll << " (chance " << t.chance_nll << ")\n";
  EXPECT_LE(err, 0.05);
  EXPECT_GE(rho, 0.95);
  EXPECT_LT(t.cells[0].cv_nll + 3 * t.cells[0].cv_nll_se, t.chance_nll);
  // The raw weights carry the inverse temperature: their ratio is the truth's.
  EXPECT_NEAR(t.cells[0].w[4] / t.cells[0].w[6], 1.0 / 0.6, 0.35);
}

// Negative control: answers at random on the same kind of trials carry no
// truth; the held-out likelihood is no better than chance and the bar fails.
TEST(ChoiceFit, RandomAnswersAreNoBetterThanChance) {
  const plm::Metric m = planted(kTruth);
  const World w = world(m);
  const plm::ChoiceTrials trials = simulate(w, 29, 0.1, true, 21);
  const plm::FitTable t = plm::fit_choice_table(w.features, trials, plm::mannequin_weight_groups(), choice_table_options(true));
  const double err = max_share_error(t.cells[0].standardised, truth_shares(w, m));
  const double rho = spearman_to_truth(w, t);
  std::cout << "random answers: CV NLL/trial " << t.cells[0].cv_nll << " ± " << t.cells[0].cv_nll_se << " (chance "
            << t.chance_nll << "), max standardised error " << err << ", spearman " << rho << "\n";
  EXPECT_GE(t.cells[0].cv_nll, t.chance_nll - t.cells[0].cv_nll_se);
  EXPECT_TRUE(err > 0.05 || !(rho >= 0.95));
}

}  // namespace
