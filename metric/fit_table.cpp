#include "metric/fit_table.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include "metric/difference_bank.h"
#include "metric/features.h"
#include "metric/parallel.h"
#include "metric/stats.h"

namespace plm {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

const std::vector<Component> kAll = {Component::angles, Component::positions, Component::velocities};

// Golden-section search of f over [lo, hi] after a coarse grid (the objective
// in n or s can have more than one dip); returns the best argument found.
template <class F>
double grid_then_golden(F&& f, double lo, double hi, int grid, int iterations) {
  std::vector<double> xs(grid), fs(grid);
  for (int i = 0; i < grid; ++i) xs[i] = lo + (hi - lo) * i / (grid - 1), fs[i] = f(xs[i]);
  const int b = static_cast<int>(std::min_element(fs.begin(), fs.end()) - fs.begin());
  double a = xs[std::max(0, b - 1)], d = xs[std::min(grid - 1, b + 1)];
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = d - r * (d - a), x2 = a + r * (d - a);
  double f1 = f(x1), f2 = f(x2);
  double best_x = xs[b], best_f = fs[b];
  for (int it = 0; it < iterations; ++it) {
    if (f1 < f2) d = x2, x2 = x1, f2 = f1, x1 = d - r * (d - a), f1 = f(x1);
    else a = x1, x1 = x2, f1 = f2, x2 = a + r * (d - a), f2 = f(x2);
  }
  if (f1 < best_f) best_x = x1, best_f = f1;
  if (f2 < best_f) best_x = x2, best_f = f2;
  return best_x;
}

// Phases per pair where a clip distance is likely to be minimal, for the outer
// searches (a 1-D search evaluates many shapes; restricting each pair to K
// candidate phases makes an evaluation K/N as costly). Votes: the argmin of
// each table under uniform, one-hot and the given fitted weights; the K most
// voted, padded with neighbours of the winner. The final fit at the chosen
// parameter uses all N phases, so the reported cell is exact.
std::vector<std::vector<int>> candidate_phases(const std::vector<const PhaseGroupTable*>& tables,
                                               const std::vector<std::vector<double>>& fitted, int K) {
  const int P = tables[0]->pairs, N = tables[0]->phases;
  K = std::min(K, N);
  std::vector<std::vector<int>> out(P);
  for (int p = 0; p < P; ++p) {
    std::vector<int> votes(N, 0);
    for (const PhaseGroupTable* T : tables) {
      const int G = T->groups;
      std::vector<std::vector<double>> trials = {std::vector<double>(G, 1.0)};
      for (int g = 0; g < G; ++g) {
        trials.push_back(std::vector<double>(G, 0.0));
        trials.back()[g] = 1.0;
      }
      for (const auto& w : fitted)
        if (static_cast<int>(w.size()) == G) trials.push_back(w);
      for (const auto& w : trials) {
        int at = 0;
        predict(*T, p, w, 0.0, &at);
        ++votes[at];
      }
    }
    std::vector<int> order(N);
    for (int f = 0; f < N; ++f) order[f] = f;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return votes[a] > votes[b]; });
    std::vector<int>& c = out[p];
    for (int f : order)
      if (votes[f] > 0 && static_cast<int>(c.size()) < K) c.push_back(f);
    for (int d = 1; static_cast<int>(c.size()) < K; ++d)
      for (int f : {(order[0] + d) % N, (order[0] - d + N) % N})
        if (static_cast<int>(c.size()) < K && std::find(c.begin(), c.end(), f) == c.end()) c.push_back(f);
  }
  return out;
}

}  // namespace

std::vector<FitCell> table_cells() {
  std::vector<FitCell> cells;
  const std::vector<std::pair<std::string, std::vector<Component>>> sets = {
      {"angles", {Component::angles}}, {"positions", {Component::positions}},
      {"velocities", {Component::velocities}}, {"all", kAll}};
  struct S { const char* name; Shaping s; bool scale; };
  const S shapes[] = {{"squared", Shaping::squared, false}, {"manhattan", Shaping::manhattan, false},
                      {"sigmoid", Shaping::sigmoid, false}, {"sigmoid-s", Shaping::sigmoid, true},
                      {"power", Shaping::power, false}};
  for (const auto& [cname, comps] : sets)
    for (const S& s : shapes) {
      FitCell c;
      c.name = cname + "-" + s.name;
      c.components = comps;
      c.shaping = s.s;
      c.fit_scale = s.scale;
      c.scales.assign(comps.size(), 1.0);
      cells.push_back(c);
    }
  return cells;
}

Metric FitTable::metric(int cell) const {
  const FitCell& fc = cells.at(cell);
  Metric m;
  m.groups = groups;
  m.samples_per_cycle = samples;
  m.stimulus_set_hash = stimulus_set_hash;
  m.c = fc.c;
  const int G = groups.group_count();
  for (size_t t = 0; t < fc.components.size(); ++t) {
    MetricTerm term;
    term.component = fc.components[t];
    term.shaping = fc.shaping;
    term.n = fc.n;
    term.scale = fc.scales[t];
    term.group_weights.assign(fc.w.begin() + t * G, fc.w.begin() + (t + 1) * G);
    m.terms.push_back(term);
  }
  m.fit = {{"cell", fc.name},        {"difference", fc.difference}, {"rmse", fc.rmse},
           {"pearson", fc.pearson},  {"spearman", fc.spearman},     {"cv_rmse", fc.cv_rmse},
           {"pairs", pairs.size()},  {"missing_pairs", missing_pairs}, {"starts", options.starts},
           {"seed", options.seed},   {"method", options.method == FitMethod::exact ? "exact" : "gd"}};
  if (noise_ceiling) m.fit["noise_ceiling"] = *noise_ceiling;
  return m;
}

FitTable fit_table(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
                   const std::vector<double>& target, const WeightGroups& groups, const TableOptions& opt) {
  const auto t_total = Clock::now();
  FitTable table;
  table.pairs = pairs;
  table.target = target;
  table.groups = groups;
  table.options = opt.fit;
  table.samples = opt.samples;
  table.bootstrap = opt.bootstrap;
  const int threads = std::max(1, opt.fit.threads);
  const int G = groups.group_count();
  const int P = static_cast<int>(pairs.size());

  std::vector<FitCell> cells;
  for (FitCell& c : table_cells())
    if (opt.cells.empty() || std::find(opt.cells.begin(), opt.cells.end(), c.name) != opt.cells.end())
      cells.push_back(c);
  auto wanted = [&](Component comp, bool outer) {
    for (const FitCell& c : cells)
      for (Component k : c.components)
        if (k == comp && (!outer || c.fit_scale || c.shaping == Shaping::power)) return true;
    return false;
  };
  // Keep log differences in memory only where an outer search will reuse them and they fit.
  const double block_bytes = 4.0 * opt.samples * opt.samples * (features.empty() ? 0 : features[0].positions[0].size());
  const bool store_ok = block_bytes * P * 3 < 3.0e9;

  // Precomputation: differences per component and the fixed-shape tables.
  auto t0 = Clock::now();
  std::vector<std::unique_ptr<DifferenceBank>> bank(3);
  std::vector<std::vector<PhaseGroupTable>> fixed(3);  // squared, manhattan, sigmoid(1)
  const std::vector<ShapeSpec> fixed_shapes = {{Shaping::squared}, {Shaping::manhattan}, {Shaping::sigmoid}};
  for (int k = 0; k < 3; ++k) {
    if (!wanted(kAll[k], false)) continue;
    bank[k] = std::make_unique<DifferenceBank>(features, pairs, kAll[k], groups, store_ok && wanted(kAll[k], true),
                                               threads);
    fixed[k] = bank[k]->tables(fixed_shapes);
  }
  table.time.precompute = since(t0);

  const int total_steps = static_cast<int>(cells.size()) * (opt.cross_validate ? 2 : 1) + 1;
  int steps = 0;
  auto tick = [&] {
    if (opt.progress) opt.progress(std::min(1.0, static_cast<double>(++steps) / total_steps));
  };
  auto account = [&](const FitResult& r) {
    table.time.align += r.seconds_align / threads;
    table.time.nnls += r.seconds_nnls / threads;
  };
  FitOptions inner = opt.fit;
  inner.starts = std::max(20, opt.fit.starts / 10);

  // Tables of a cell for given n and scales.
  auto tables_for = [&](const FitCell& c, double n, const std::vector<double>& scales,
                        const std::vector<std::vector<int>>& candidates = {}) {
    std::vector<PhaseGroupTable> parts;
    for (size_t t = 0; t < c.components.size(); ++t) {
      const int k = static_cast<int>(c.components[t]);
      const int fixed_index = c.shaping == Shaping::squared ? 0 : c.shaping == Shaping::manhattan ? 1 : 2;
      if (c.shaping != Shaping::power && scales[t] == 1.0 && candidates.empty()) {
        parts.push_back(fixed[k][fixed_index]);
      } else {
        const auto t1 = Clock::now();
        parts.push_back(bank[k]->tables({{c.shaping, n, scales[t]}}, candidates)[0]);
        table.time.outer_tables += since(t1);
      }
    }
    if (parts.size() == 1) return parts[0];
    std::vector<const PhaseGroupTable*> ptrs;
    for (const auto& p : parts) ptrs.push_back(&p);
    return concatenate(ptrs);
  };

  std::vector<PhaseGroupTable> cell_table(cells.size());
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    FitCell& c = cells[ci];
    std::vector<std::vector<double>> warm;
    std::vector<std::vector<int>> cand;
    if (c.shaping == Shaping::power || (c.fit_scale && c.components.size() == 1)) {
      std::vector<const PhaseGroupTable*> ts;
      std::vector<std::vector<double>> fitted;
      for (Component k : c.components)
        for (int s = 0; s < 3; ++s) ts.push_back(&fixed[static_cast<int>(k)][s]);
      for (const FitCell& o : cells)
        if (!o.w.empty() && o.components.size() == 1) fitted.push_back(o.w);
      cand = candidate_phases(ts, fitted, 12);
    }
    if (c.shaping == Shaping::power) {
      // Outer 1-D search on n (one n for all components of the cell), exact inner fit.
      auto f = [&](double n) {
        const PhaseGroupTable T = tables_for(c, n, c.scales, cand);
        const FitResult r = fit_weights(T, target, {}, inner, warm);
        account(r);
        warm = {r.w};
        return r.sse;
      };
      c.n = grid_then_golden(f, 0.05, 3.0, 6, 10);
    } else if (c.fit_scale && c.components.size() == 1) {
      // Outer search on log10 s over four decades around the natural unit.
      auto f = [&](double ls) {
        const PhaseGroupTable T = tables_for(c, 1.0, {std::pow(10.0, ls)}, cand);
        const FitResult r = fit_weights(T, target, {}, inner, warm);
        account(r);
        warm = {r.w};
        return r.sse;
      };
      c.scales[0] = std::pow(10.0, grid_then_golden(f, -3.0, 1.0, 6, 10));
    } else if (c.fit_scale) {
      // All three: each component keeps the scale its own cell found.
      for (size_t t = 0; t < c.components.size(); ++t)
        for (const FitCell& o : cells)
          if (o.fit_scale && o.components.size() == 1 && o.components[0] == c.components[t]) c.scales[t] = o.scales[0];
    }
    cell_table[ci] = tables_for(c, c.n, c.scales);
    const FitResult r = fit_weights(cell_table[ci], target, {}, opt.fit, warm);
    account(r);
    c.w = r.w;
    c.c = r.c;
    c.predicted.resize(P);
    for (int p = 0; p < P; ++p) c.predicted[p] = predict(cell_table[ci], p, c.w, c.c);
    double sse = 0;
    for (int p = 0; p < P; ++p) sse += (c.predicted[p] - target[p]) * (c.predicted[p] - target[p]);
    c.difference = std::sqrt(sse);
    c.rmse = P > 0 ? std::sqrt(sse / P) : 0.0;
    c.pearson = pearson(c.predicted, target);
    c.spearman = spearman(c.predicted, target);
    tick();
  }

  // Leave-one-walker-out CV: refit without walker i's pairs (n and s held at the full fit), predict them.
  if (opt.cross_validate) {
    const auto t1 = Clock::now();
    int W = 0;
    for (const auto& [a, b] : pairs) W = std::max({W, a + 1, b + 1});
    FitOptions cvo = opt.fit;
    cvo.starts = std::max(10, opt.fit.starts / 50);
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      FitCell& c = cells[ci];
      double sse = 0;
      int count = 0;
      for (int i = 0; i < W; ++i) {
        std::vector<int> rows, held;
        for (int p = 0; p < P; ++p) (pairs[p].first == i || pairs[p].second == i ? held : rows).push_back(p);
        if (held.empty() || rows.empty()) continue;
        const FitResult r = fit_weights(cell_table[ci], target, rows, cvo, {c.w});
        for (int p : held) {
          const double e = predict(cell_table[ci], p, r.w, r.c) - target[p];
          sse += e * e;
          ++count;
        }
      }
      // Each pair is held out twice (once per walker); the mean covers both.
      c.cv_rmse = count > 0 ? std::sqrt(sse / count) : 0.0;
      tick();
    }
    table.time.cv = since(t1);
  }

  table.best = 0;
  table.best_cv = 0;
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    if (cells[ci].difference < cells[table.best].difference) table.best = static_cast<int>(ci);
    if (cells[ci].cv_rmse < cells[table.best_cv].cv_rmse) table.best_cv = static_cast<int>(ci);
  }

  // Bootstrap over pairs for the best cell: 95 % percentile intervals of each weight.
  if (opt.bootstrap > 0 && !cells.empty() && P > 0) {
    const auto t1 = Clock::now();
    FitCell& c = cells[table.best];
    std::mt19937_64 rng(opt.fit.seed ^ 0x9e3779b97f4a7c15ull);
    std::uniform_int_distribution<int> pick(0, P - 1);
    std::vector<std::vector<int>> samples(opt.bootstrap);
    for (auto& s : samples)
      for (int k = 0; k < P; ++k) s.push_back(pick(rng));
    std::vector<std::vector<double>> ws(opt.bootstrap);
    FitOptions bo = opt.fit;
    bo.starts = 5;
    bo.threads = 1;
    parallel_for(opt.bootstrap, threads, [&](int b, int) {
      // Duplicated rows count with their multiplicity in the least-squares fit.
      ws[b] = fit_weights(cell_table[table.best], target, samples[b], bo, {c.w}).w;
    });
    c.w_interval.resize(c.w.size());
    for (size_t g = 0; g < c.w.size(); ++g) {
      std::vector<double> v;
      for (const auto& w : ws) v.push_back(w[g]);
      std::sort(v.begin(), v.end());
      c.w_interval[g] = {v[static_cast<size_t>(0.025 * (v.size() - 1))], v[static_cast<size_t>(0.975 * (v.size() - 1))]};
    }
    table.time.bootstrap = since(t1);
  }
  (void)G;
  tick();
  table.cells = std::move(cells);
  table.time.total = since(t_total);
  return table;
}

Result<FitTable> fit_paper_table(const StimulusSet& set, const PerceptualMatrix& matrix, const std::string& matrix_file,
                                 const TableOptions& options) {
  const auto t0 = Clock::now();
  std::vector<const Walker*> walkers;
  for (size_t i = 0; i < matrix.walkers.size(); ++i) {
    const Walker* w = set.find(matrix.walkers[i]);
    if (!w)
      return InputError{matrix_file, "key walkers[" + std::to_string(i) + "]",
                        "walker '" + matrix.walkers[i] + "' is not in the stimulus set '" + set.name + "'"};
    if (w->loop.skeleton.names != mannequin_skeleton().names)
      return InputError{matrix_file, "key walkers[" + std::to_string(i) + "]",
                        "walker '" + w->id + "' is not on the mannequin skeleton the weight groups refer to"};
    if (w->loop.frame_count() < 3 || w->loop.frame_rate <= 0)
      return InputError{matrix_file, "key walkers[" + std::to_string(i) + "]", "walker '" + w->id + "' has no loop"};
    walkers.push_back(w);
  }
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> target;
  int missing = 0;
  const int W = static_cast<int>(walkers.size());
  for (int a = 0; a < W; ++a)
    for (int b = a + 1; b < W; ++b) {
      if (!matrix.difference[a][b]) {
        ++missing;
        continue;
      }
      pairs.emplace_back(a, b);
      target.push_back(*matrix.difference[a][b]);
    }
  if (pairs.size() < 4) return InputError{matrix_file, "key difference", "fewer than 4 present pairs to fit"};
  std::vector<WalkerFeatures> features(W);
  parallel_for(W, std::max(1, options.fit.threads), [&](int i, int) {
    features[i] = compute_features(*walkers[i], options.samples);
  });
  const double tf = since(t0);
  FitTable t = fit_table(features, pairs, target, mannequin_weight_groups(), options);
  t.walkers = matrix.walkers;
  t.missing_pairs = missing;
  t.noise_ceiling = matrix.noise_ceiling;
  t.stimulus_set_hash = set.hash;
  t.time.features = tf;
  t.time.total += tf;
  return t;
}

}  // namespace plm
