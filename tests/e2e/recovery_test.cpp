// Parameter recovery: simulated observers whose ground truth is a known metric
// file answer a whole study (the paper's 29 participants × 63 trials); the
// analysis and both fits must bring that metric back, the choice model closer
// than the paper's fit of D. Weights are compared in standardised form (each
// group's share of the variance of the distances over pairs), so a barely
// varying group cannot hide behind a huge raw weight. Negative control: the
// same trials with each chosen pair replaced by a random pair of its own four
// walkers must fail the bar and fit no better than chance held out.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "e2e_util.h"
#include "metric/cell_tables.h"
#include "metric/features.h"
#include "metric/metric.h"
#include "metric/stats.h"
#include "stimuli/procedural_walker.h"

namespace plm::e2e {
namespace {

constexpr int kParticipants = 29;  // the paper's
const char* const kCell = "angles-manhattan";

struct Truth {
  std::vector<WalkerFeatures> features;
  std::vector<double> distances;  // all pairs a<b of default21
  std::vector<double> shares;     // standardised weights of the truth metric
};

const Truth& truth() {
  static const Truth t = [] {
    Truth x;
    auto m = Metric::load(kData + "/truth-angles-manhattan-metric.json");
    auto set = builtin_stimulus_set("default21");
    EXPECT_TRUE(m.ok() && set.ok());
    for (const auto& w : set->walkers) x.features.push_back(compute_features(w, m->samples()));
    for (size_t a = 0; a < x.features.size(); ++a)
      for (size_t b = a + 1; b < x.features.size(); ++b)
        x.distances.push_back(m->clip_distance(x.features[a], x.features[b]));
    x.shares = standardised_weights(*m, x.features);
    return x;
  }();
  return t;
}

struct Fitted {
  std::vector<double> shares;  // standardised weights of the fitted metric
  double max_error = 0;        // largest |share − truth share| over the groups
  double rho = 0;              // Spearman of fitted against true pair distances
};

Fitted compare_to_truth(const fs::path& metric_file) {
  Fitted f;
  auto m = Metric::load(metric_file.string());
  if (!m.ok()) {
    ADD_FAILURE() << m.error().to_string();
    return f;
  }
  const Truth& t = truth();
  f.shares = standardised_weights(*m, t.features);
  for (size_t g = 0; g < t.shares.size(); ++g) f.max_error = std::max(f.max_error, std::abs(f.shares[g] - t.shares[g]));
  std::vector<double> d;
  for (size_t a = 0; a < t.features.size(); ++a)
    for (size_t b = a + 1; b < t.features.size(); ++b) d.push_back(m->clip_distance(t.features[a], t.features[b]));
  f.rho = spearman(d, t.distances);
  return f;
}

std::string shares_text(const std::vector<double>& s) {
  const auto names = mannequin_weight_groups().names;
  std::string o;
  for (size_t g = 0; g < s.size(); ++g)
    if (std::abs(s[g]) >= 0.005) o += " " + names[g] + " " + std::to_string(s[g]).substr(0, 5);
  return o;
}

// The study: sessions, the analysis, the tidy export.
void run_study(const fs::path& dir, const std::string& observer) {
  for (int p = 1; p <= kParticipants; ++p) {
    const std::string id = "P" + std::to_string(p);
    const RunResult r = run(q(tool("plm-experiment")) + " --participant " + id + " --db " + id +
                                ".sqlite --headless --simulate " + q(kData + "/" + observer) +
                                " --seed " + std::to_string(1000 + p),
                            dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  RunResult r = run(q(tool("plm-analyze")) + " . --out results --include-simulated", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run(q(tool("plm-analyze")) + " export . --csv trials.csv", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Both methods on the truth's cell.
nlohmann::json fit(const fs::path& dir, const std::string& trials, const std::string& out, bool with_matrix) {
  const RunResult r = run(q(tool("plm-fit")) + (with_matrix ? " --matrix results/matrix.json --model both" : "") +
                              " --trials " + trials + " --cells " + kCell + " --out " + out +
                              " --starts 100 --choice-starts 50 --bootstrap 20",
                          dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_json(dir / out / "choice-table.json")["cells"][0];
}

// The tidy CSV with every answered trial's chosen pair replaced by a random
// pair of its own four walkers (columns 6–9 shown, 10–11 chosen).
void shuffle_answers(const fs::path& in, const fs::path& out) {
  std::istringstream lines(read_file(in));
  std::ofstream o(out);
  std::mt19937_64 rng(77);
  std::string line;
  std::getline(lines, line);
  o << line << "\n";
  while (std::getline(lines, line)) {
    // Split keeping empty fields, also a trailing one (no field of this file is quoted).
    std::vector<std::string> f(1);
    for (char ch : line) {
      if (ch == ',') f.emplace_back();
      else f.back().push_back(ch);
    }
    if (f.size() > 10 && f[4] == "answered") {
      const int a = static_cast<int>(rng() % 4);
      int b = static_cast<int>(rng() % 3);
      b += b >= a;
      f[9] = f[5 + a], f[10] = f[5 + b];
    }
    for (size_t k = 0; k < f.size(); ++k) o << (k ? "," : "") << f[k];
    o << "\n";
  }
}

// Truth: forearm 1.0, thigh 0.6, every other group 0; observers choose by the
// softmax of the truth distances (temperature 0.1 of the mean distance).
TEST(Recovery, ChoiceModelRecoversTheSoftmaxObserversTruthTwiceAsWellAsTheDifferenceFit) {
  ScratchDir scratch("recovery-softmax");
  run_study(scratch.path(), "truth-softmax-observer.json");
  const nlohmann::json cell = fit(scratch.path(), "trials.csv", "fit", true);
  const Fitted choice = compare_to_truth(scratch.path() / "fit/metrics/choice" / (std::string(kCell) + ".json"));
  const Fitted paper = compare_to_truth(scratch.path() / "fit/metrics" / (std::string(kCell) + ".json"));
  std::cout << "truth shares:" << shares_text(truth().shares) << "\n"
            << "choice shares:" << shares_text(choice.shares) << " (max error " << choice.max_error << ", rho "
            << choice.rho << ")\n"
            << "difference-method shares:" << shares_text(paper.shares) << " (max error " << paper.max_error
            << ", rho " << paper.rho << ")\n"
            << "held-out NLL/trial " << cell["cv_nll_per_trial"] << " ± " << cell["cv_nll_se"] << "\n";
  EXPECT_LE(choice.max_error, 0.05);
  EXPECT_GE(choice.rho, 0.95);
  EXPECT_GE(paper.max_error, 2.0 * choice.max_error) << "the choice fit should be at least twice as close";

  // Negative control on the same trials: random answers must fail the bar and
  // fit no better than chance held out (6 outcomes).
  shuffle_answers(scratch.path() / "trials.csv", scratch.path() / "shuffled.csv");
  const nlohmann::json random_cell = fit(scratch.path(), "shuffled.csv", "fit-shuffled", false);
  const Fitted control =
      compare_to_truth(scratch.path() / "fit-shuffled/metrics/choice" / (std::string(kCell) + ".json"));
  const double chance = std::log(6.0), cv = random_cell["cv_nll_per_trial"], se = random_cell["cv_nll_se"];
  std::cout << "negative control: held-out NLL/trial " << cv << " ± " << se << " (chance " << chance
            << "), max error " << control.max_error << ", rho " << control.rho << "\n";
  EXPECT_GE(cv, chance - se);
  EXPECT_TRUE(control.max_error > 0.05 || !(control.rho >= 0.95)) << "random answers must fail the recovery bar";
}

// The noisy-argmin observer (Gaussian noise on each pair, the closest chosen)
// answers by a rule the choice model does not assume; the bar is 0.10.
TEST(Recovery, ChoiceModelRecoversTheArgminObserversTruth) {
  ScratchDir scratch("recovery-argmin");
  run_study(scratch.path(), "truth-metric-observer.json");
  fit(scratch.path(), "trials.csv", "fit", true);
  const Fitted choice = compare_to_truth(scratch.path() / "fit/metrics/choice" / (std::string(kCell) + ".json"));
  const Fitted paper = compare_to_truth(scratch.path() / "fit/metrics" / (std::string(kCell) + ".json"));
  std::cout << "choice shares:" << shares_text(choice.shares) << " (max error " << choice.max_error << ", rho "
            << choice.rho << ")\ndifference-method shares:" << shares_text(paper.shares) << " (max error "
            << paper.max_error << ", rho " << paper.rho << ")\n";
  EXPECT_LE(choice.max_error, 0.10);
  EXPECT_GE(choice.rho, 0.9);
  EXPECT_GE(paper.rho, 0.9);
}

}  // namespace
}  // namespace plm::e2e
