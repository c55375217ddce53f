// Parameter recovery: simulated observers whose ground truth is a known metric
// file answer a whole study; the analysis and the fit must bring that metric
// back. A negative control (observers answering at random) must fail the bar.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "e2e_util.h"
#include "metric/metric.h"
#include "stimuli/procedural_walker.h"

namespace plm::e2e {
namespace {

const std::string kData = std::string(PLM_SOURCE_DIR) + "/tests/e2e/data";
// Twice the paper's 29: the weights, not only the ranking, are checked.
constexpr int kParticipants = 60;

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    for (size_t k = i; k <= j; ++k) r[idx[k]] = (i + j) / 2.0;  // ties share the mean rank
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / y.size();
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

double spearman(const std::vector<double>& x, const std::vector<double>& y) { return pearson(ranks(x), ranks(y)); }

struct Recovery {
  double rho = 0;                   // fitted vs true distances over all walker pairs
  std::map<std::string, double> weights;  // fitted, normalised to sum 1
};

// Runs the study with `observer`, fits, and compares the fitted angles-manhattan
// metric with the truth.
Recovery run_study(const fs::path& dir, const std::string& observer) {
  for (int p = 1; p <= kParticipants; ++p) {
    const std::string id = "P" + std::to_string(p);
    const RunResult r = run(q(tool("plm-experiment")) + " --participant " + id + " --db " + id +
                                ".sqlite --headless --simulate " + q(kData + "/" + observer) +
                                " --seed " + std::to_string(1000 + p),
                            dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  RunResult r = run(q(tool("plm-analyze")) + " . --out results", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run(q(tool("plm-fit")) + " --matrix results/matrix.json --out fit --starts 100 --bootstrap 20 --no-cv", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;

  Recovery out;
  auto truth = Metric::load(kData + "/truth-angles-manhattan-metric.json");
  auto fitted = Metric::load((dir / "fit/metrics/angles-manhattan.json").string());
  auto set = builtin_stimulus_set("default21");
  if (!truth.ok() || !fitted.ok() || !set.ok()) {
    ADD_FAILURE() << "cannot load the metrics or the set";
    return out;
  }
  std::vector<double> t, f;
  for (size_t a = 0; a < set->walkers.size(); ++a)
    for (size_t b = a + 1; b < set->walkers.size(); ++b) {
      t.push_back(truth->clip_distance(set->walkers[a], set->walkers[b]));
      f.push_back(fitted->clip_distance(set->walkers[a], set->walkers[b]));
    }
  out.rho = spearman(t, f);
  const auto j = read_json(dir / "fit/metrics/angles-manhattan.json");
  double sum = 0;
  for (auto& [g, w] : j["terms"][0]["weights"].items()) sum += w.get<double>();
  for (auto& [g, w] : j["terms"][0]["weights"].items()) out.weights[g] = sum > 0 ? w.get<double>() / sum : 0.0;
  return out;
}

// Truth: forearm 1.0, thigh 0.6, every other group 0 (normalised 0.625 / 0.375).
TEST(Recovery, FittedMetricRecoversTheObserversTruth) {
  ScratchDir scratch("recovery");
  const Recovery r = run_study(scratch.path(), "truth-metric-observer.json");
  std::cout << "recovery: spearman " << r.rho << ", forearm " << r.weights.at("forearm") << ", thigh "
            << r.weights.at("thigh") << "\n";
  EXPECT_GE(r.rho, 0.9);
  // Tolerance 0.2 on weights normalised to sum 1 (measured: forearm 0.47,
  // thigh 0.39, upper arm 0.14). Why not tighter: observers see distances
  // only through 1-of-6 choices, so D = 1 - chosen/shown is a saturating,
  // not linear, function of the true distance; the linear model then moves
  // some weight to groups that vary with the far pairs (the upper arm swings
  // with the forearm in default21). Each D cell also carries sampling noise
  // (~100 showings per pair, SE ~0.04). The ranking of pairs is what the
  // metric is for, and it is checked by rho above.
  EXPECT_NEAR(r.weights.at("forearm"), 0.625, 0.2);
  EXPECT_NEAR(r.weights.at("thigh"), 0.375, 0.2);
  double others = 0;
  for (const auto& [g, w] : r.weights)
    if (g != "forearm" && g != "thigh") others += w;
  EXPECT_LE(others, 0.2);
}

// Negative control: observers that answer at random carry no truth; the same
// bar must fail.
TEST(Recovery, RandomResponsesFailTheBar) {
  ScratchDir scratch("recovery-shuffled");
  const Recovery r = run_study(scratch.path(), "shuffled-observer.json");
  std::cout << "negative control: spearman " << r.rho << "\n";
  EXPECT_LT(r.rho, 0.9);
}

}  // namespace
}  // namespace plm::e2e
