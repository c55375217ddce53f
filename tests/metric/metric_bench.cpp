// Speed of the fit (Google Benchmark; run by scripts/bench).
//   BM_Table21       the whole table on default21 (N = 100, 1000 starts, outer searches)
//   BM_OneCellScale  precomputation + one cell's fit for W procedural walkers (W = 200: 19,900 pairs)
//   BM_OneCellScaleUncoordinated  the same for synthetic walkers whose joints swing on independent
//                    phases (the worst case for the fit's phase pruning)
//   BM_Samples       the same for 50 walkers at several N (how time grows with samples per cycle)
//   BM_AngleCellScale  one angle cell (angles-manhattan) on 100 and 200 walkers, coordinated and not
//   BM_ChoiceTable21 the choice method's whole table on 29 × 63 simulated trials of default21
//                    (args: whether CV runs, starts per cell)
//   BM_ChoiceBootstrap21  200 participant resamples of one cell (angles-manhattan)
//   BM_ChoiceStarts  one cell at 10, 100 and 1000 starts: the counter best_nll shows whether
//                    more starts change the optimum
//   BM_PowerShaping  uⁿ over rows of 100 samples, one thread: metric/fast_pow.h as the fit
//                    uses it (0), its portable build (1), and Eigen's float log and exp (2)
// Counters say where the time goes: precompute, outer-search tables, align, nnls, cv.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "metric/fast_pow.h"
#include "metric/features.h"
#include "metric/fit_table.h"
#include "stimuli/parallel.h"
#include "stimuli/procedural_walker.h"
#include "synthetic_walkers.h"

namespace {

void report(benchmark::State& state, const plm::FitTable& t) {
  state.counters["precompute_s"] = t.time.precompute;
  state.counters["outer_tables_s"] = t.time.outer_tables;
  state.counters["align_s"] = t.time.align;
  state.counters["nnls_s"] = t.time.nnls;
  state.counters["cv_s"] = t.time.cv;
  state.counters["bootstrap_s"] = t.time.bootstrap;
  state.counters["pairs"] = static_cast<double>(t.pairs.size());
}

void run_table(benchmark::State& state, bool cv) {
  auto set = plm::builtin_stimulus_set("default21");
  if (!set) {
    state.SkipWithError("default21 unavailable");
    return;
  }
  plm::PerceptualMatrix m;
  m.walkers = set->ids();
  const int W = static_cast<int>(m.walkers.size());
  m.difference.assign(W, std::vector<std::optional<double>>(W, 0.0));
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b)
      if (a != b) m.difference[a][b] = 0.3 + 0.02 * ((a * 7 + b * 7) % 17) + ((a < 14) != (b < 14) ? 0.2 : 0.0);
  plm::TableOptions o;
  o.fit.starts = 1000;
  o.fit.threads = 2;
  o.cross_validate = cv;
  o.bootstrap = cv ? 200 : 0;
  for (auto _ : state) {
    auto t = plm::fit_paper_table(*set, m, "bench", o);
    benchmark::DoNotOptimize(t.ok());
    report(state, *t);
    state.counters["features_s"] = t->time.features;
  }
}

void BM_Table21(benchmark::State& state) { run_table(state, false); }
void BM_Table21WithCvAndBootstrap(benchmark::State& state) { run_table(state, true); }

// W procedural walkers (default21's generator, drawn from successive seeds):
// coordinated gaits, as real walks are.
std::vector<plm::WalkerFeatures> procedural_features(int W, int N) {
  std::vector<plm::GaitStyle> styles;
  for (uint64_t seed = 1; static_cast<int>(styles.size()) < W; ++seed)
    for (const auto& d : plm::default21_styles(seed))
      if (static_cast<int>(styles.size()) < W) styles.push_back(d.style);
  std::vector<plm::WalkerFeatures> f(W);
  plm::parallel_for(W, 2, [&](int i, int) {
    plm::Walker w;
    w.id = "P" + std::to_string(i);
    w.loop = plm::generate_gait_loop(styles[i], 120.0);
    w.period = w.loop.frame_count() / w.loop.frame_rate;
    f[i] = plm::compute_features(w, N);
  });
  return f;
}

// Synthetic walkers: every joint on its own random phase (no coordination),
// the worst case for phase pruning.
std::vector<plm::WalkerFeatures> synthetic_features(int W, int N) {
  std::vector<plm::WalkerFeatures> f(W);
  plm::parallel_for(W, 2, [&](int i, int) { f[i] = plm::compute_features(plm::testing::synthetic_walker(i), N); });
  return f;
}

void one_cell(benchmark::State& state, int W, int N, bool walking = true,
              const std::string& cell = "positions-manhattan") {
  const std::vector<plm::WalkerFeatures> f = walking ? procedural_features(W, N) : synthetic_features(W, N);
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> target;
  for (int a = 0; a < W; ++a)
    for (int b = a + 1; b < W; ++b) pairs.emplace_back(a, b), target.push_back(0.2 + 0.6 * ((a * 31 + b * 17) % 97) / 97.0);
  plm::TableOptions o;
  o.samples = N;
  o.cells = {cell};
  o.cross_validate = false;
  o.bootstrap = 0;
  o.fit.starts = 1000;
  for (auto _ : state) {
    const auto t = plm::fit_table(f, pairs, target, plm::mannequin_weight_groups(), o);
    benchmark::DoNotOptimize(t.cells[0].difference);
    report(state, t);
  }
}

void BM_OneCellScale(benchmark::State& state) { one_cell(state, static_cast<int>(state.range(0)), 100); }
void BM_OneCellScaleUncoordinated(benchmark::State& state) {
  one_cell(state, static_cast<int>(state.range(0)), 100, false);
}
void BM_Samples(benchmark::State& state) { one_cell(state, 50, static_cast<int>(state.range(0))); }
// An angle cell (quaternion differences: the costliest component) on W walkers:
// arg 1 coordinated procedural gaits, arg 0 independent joint phases (the
// worst case; real retargeted walks lie between the two).
void BM_AngleCellScale(benchmark::State& state) {
  one_cell(state, static_cast<int>(state.range(0)), 100, state.range(1) != 0, "angles-manhattan");
}

// 29 participants × 63 trials of four distinct random walkers, answered by the
// softmax of an angles-manhattan truth (forearm 1, thigh 0.6) at temperature 0.1.
struct ChoiceStudy {
  std::vector<plm::WalkerFeatures> features;
  plm::ChoiceTrials trials;
};

const ChoiceStudy& choice_study() {
  static const ChoiceStudy s = [] {
    ChoiceStudy c;
    auto set = plm::builtin_stimulus_set("default21");
    for (const auto& w : set->walkers) c.features.push_back(plm::compute_features(w, 100));
    plm::Metric m;
    m.terms = {{plm::Component::angles, plm::Shaping::manhattan, 1.0, 1.0, {0, 0, 0, 0, 1.0, 0, 0.6, 0, 0}}};
    const int W = static_cast<int>(c.features.size());
    std::vector<double> d(W * W, 0.0);
    double mean = 0;
    for (int a = 0; a < W; ++a)
      for (int b = a + 1; b < W; ++b)
        mean += 2 * (d[a * W + b] = d[b * W + a] = m.clip_distance(c.features[a], c.features[b])) / (W * (W - 1));
    c.trials.walkers = set->ids();
    std::mt19937_64 rng(5);
    auto unit = [&] { return static_cast<double>(rng() >> 11) / 9007199254740992.0; };
    for (int i = 0; i < 29; ++i) {
      c.trials.participants.push_back("P" + std::to_string(i));
      for (int k = 0; k < 63; ++k) {
        plm::ChoiceTrial t;
        t.participant = i;
        for (int s = 0; s < 4; ++s) {
          int x;
          do x = static_cast<int>(unit() * W);
          while (std::find(t.walkers.begin(), t.walkers.begin() + s, x) != t.walkers.begin() + s);
          t.walkers[s] = x;
        }
        double p[6], z = 0;
        for (int j = 0; j < 6; ++j)
          z += p[j] = std::exp(-d[t.walkers[plm::kTrialPairs[j][0]] * W + t.walkers[plm::kTrialPairs[j][1]]] / mean / 0.1);
        double u = unit() * z;
        for (t.chosen = 0; t.chosen < 5 && (u -= p[t.chosen]) >= 0; ++t.chosen) {
        }
        c.trials.trials.push_back(t);
      }
    }
    return c;
  }();
  return s;
}

void BM_ChoiceTable21(benchmark::State& state) {
  const ChoiceStudy& s = choice_study();
  plm::TableOptions o;
  o.choice.starts = static_cast<int>(state.range(1));
  o.choice.threads = 2;
  o.cross_validate = state.range(0) != 0;
  o.bootstrap = 0;
  for (auto _ : state) {
    const auto t = plm::fit_choice_table(s.features, s.trials, plm::mannequin_weight_groups(), o);
    benchmark::DoNotOptimize(t.cells[0].nll);
    report(state, t);
    double nll = 0, least_share = 1;
    for (const auto& c : t.cells) nll += c.nll, least_share = std::min(least_share, c.starts_at_best);
    state.counters["sum_nll"] = nll;  // equal sums at 100 and 1000 starts: more starts change nothing
    state.counters["least_share_at_best"] = least_share;
  }
}

void BM_ChoiceBootstrap21(benchmark::State& state) {
  const ChoiceStudy& s = choice_study();
  plm::TableOptions o;
  o.choice.threads = 2;
  o.choice.starts = 100;
  o.cells = {"angles-manhattan"};
  o.cross_validate = false;
  o.bootstrap = 200;
  for (auto _ : state) {
    const auto t = plm::fit_choice_table(s.features, s.trials, plm::mannequin_weight_groups(), o);
    benchmark::DoNotOptimize(t.cells[0].nll);
    report(state, t);
  }
}

void BM_ChoiceStarts(benchmark::State& state) {
  const ChoiceStudy& s = choice_study();
  plm::TableOptions o;
  o.choice.starts = static_cast<int>(state.range(0));
  o.choice.threads = 2;
  o.cells = {"all-manhattan"};
  o.cross_validate = false;
  o.bootstrap = 0;
  for (auto _ : state) {
    const auto t = plm::fit_choice_table(s.features, s.trials, plm::mannequin_weight_groups(), o);
    benchmark::DoNotOptimize(t.cells[0].nll);
    state.counters["best_nll"] = t.cells[0].nll;
  }
}

}  // namespace

BENCHMARK(BM_ChoiceTable21)->Args({0, 100})->Args({0, 1000})->Args({1, 100})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_ChoiceBootstrap21)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_ChoiceStarts)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Table21)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Table21WithCvAndBootstrap)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_OneCellScale)->Arg(21)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_OneCellScaleUncoordinated)->Arg(100)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_AngleCellScale)->Args({100, 1})->Args({200, 1})->Args({200, 0})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Samples)->Arg(25)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
// One outer-search evaluation's worth of samples (210 pairs, 8 phases, 21 joints, N = 100).
void BM_PowerShaping(benchmark::State& state) {
  const int n = 100, rows = 210 * 8 * 21;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> log_u(-9.0f, 1.0f);
  std::vector<float> x(static_cast<size_t>(n) * rows);
  for (float& v : x) v = std::exp(log_u(rng));
  Eigen::ArrayXf u(n);
  double sum = 0;
  for (auto _ : state) {
    for (int r = 0; r < rows; ++r) {
      u = Eigen::Map<const Eigen::ArrayXf>(x.data() + static_cast<size_t>(r) * n, n);
      if (state.range(0) == 0) plm::kernels::pow_positive(u.data(), u.data(), n, 0.7f);
      else if (state.range(0) == 1) plm::kernels::pow_positive_portable(u.data(), u.data(), n, 0.7f);
      else u = (u.log() * 0.7f).exp();
      sum += u.sum();
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["samples"] =
      benchmark::Counter(static_cast<double>(rows) * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PowerShaping)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
