#include "metric/fit_table.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "metric/features.h"
#include "stimuli/parallel.h"
#include "metric/stats.h"
#include "stimuli/random.h"
#include "stimuli/stopwatch.h"

namespace plm {

namespace {

using Clock = std::chrono::steady_clock;


double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

// Percentile intervals of each weight over bootstrap fits, and the weights
// whose interval dwarfs them.
void weight_intervals(FitCell& c, const std::vector<std::vector<double>>& ws) {
  c.w_interval.assign(c.w.size(), {0.0, 0.0});
  c.not_identified.assign(c.w.size(), false);
  for (size_t g = 0; g < c.w.size(); ++g) {
    std::vector<double> v;
    for (const auto& w : ws) v.push_back(w[g]);
    c.w_interval[g] = {quantile(v, 0.025), quantile(v, 0.975)};
    const bool left_out = g < c.excluded.size() && c.excluded[g];
    c.not_identified[g] = !left_out && c.w_interval[g][1] - c.w_interval[g][0] > kNotIdentifiedFactor * c.w[g];
  }
}

// The cell with the lowest value of a figure (the first of equals).
int lowest(const std::vector<FitCell>& cells, double FitCell::*figure) {
  int best = 0;
  for (size_t ci = 0; ci < cells.size(); ++ci)
    if (cells[ci].*figure < cells[best].*figure) best = static_cast<int>(ci);
  return best;
}

// Each cell's held-out figure minus the best cell's, with the 95 % interval of
// its bootstrap draws.
void set_deltas(std::vector<FitCell>& cells, int best, double FitCell::*figure,
                const std::vector<std::vector<double>>& draws) {
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    cells[ci].delta = cells[ci].*figure - cells[best].*figure;
    cells[ci].delta_interval = {quantile(draws[ci], 0.025), quantile(draws[ci], 0.975)};
  }
}

int free_weights(const FitCell& c) {
  int k = 0;
  for (size_t g = 0; g < c.w.size(); ++g) k += g >= c.excluded.size() || !c.excluded[g];
  return k;
}

int shape_parameters(const FitCell& c) {
  if (c.shaping == Shaping::power) return 1;
  if (c.fit_scale) return static_cast<int>(c.components.size());
  return 0;
}

// Agreement of per-pair distances d with D: the least-squares line D ≈ c + slope·d,
// its L2 norm of residuals (the paper's "difference"), RMSE, Pearson r, Spearman ρ.
void agreement_with_d(FitCell& c, const std::vector<double>& d, const std::vector<double>& target, bool fixed_slope) {
  const double m = static_cast<double>(d.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t p = 0; p < d.size(); ++p) sx += d[p], sy += target[p], sxx += d[p] * d[p], sxy += d[p] * target[p];
  if (!fixed_slope) {
    const double var = sxx - sx * sx / m;
    c.slope = var > 0 ? (sxy - sx * sy / m) / var : 0.0;
    c.c = (sy - c.slope * sx) / m;
  }
  c.distance = d;
  c.predicted.resize(d.size());
  double sse = 0;
  for (size_t p = 0; p < d.size(); ++p) {
    c.predicted[p] = c.c + c.slope * d[p];
    sse += (c.predicted[p] - target[p]) * (c.predicted[p] - target[p]);
  }
  c.difference = std::sqrt(sse);
  c.rmse = m > 0 ? std::sqrt(sse / m) : 0.0;
  c.pearson = pearson(c.predicted, target);
  c.spearman = spearman(c.predicted, target);
}

void flag_bounds(FitTable& t) {
  for (const FitCell& c : t.cells) {
    if (c.n_at_bound) t.notes.push_back(c.name + ": n = " + std::to_string(c.n) + " is at the edge of its search range [0.01, 4]");
    if (c.scale_at_bound) t.notes.push_back(c.name + ": scale at the edge of its search range [1e-3, 10]");
    if (c.lapse_at_bound && t.model == FitModel::choice)
      t.notes.push_back(c.name + ": lapse rate " + std::to_string(c.lapse) + " at the edge of [0, " +
                        std::to_string(t.choice_options.lapse_max) + "]");
  }
}

}  // namespace

const char* to_string(FitModel m) { return m == FitModel::choice ? "choice" : "difference"; }

Metric FitTable::metric(int cell) const {
  const FitCell& fc = cells.at(cell);
  Metric m;
  m.groups = groups;
  m.samples_per_cycle = samples;
  m.stimulus_set_hash = stimulus_set_hash;
  m.calibration_c = fc.c;
  m.calibration_slope = fc.slope;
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
  nlohmann::json fit = {{"cell", fc.name}, {"model", to_string(model)}, {"difference", fc.difference},
           {"rmse", fc.rmse},       {"pearson", fc.pearson},     {"spearman", fc.spearman},
           {"pairs", pairs.size()}, {"missing_pairs", missing_pairs}, {"seed", options.seed}};
  if (model == FitModel::difference) {
    fit["cv_rmse"] = fc.cv_rmse;
    fit["starts"] = options.starts;
    fit["method"] = options.method == FitMethod::exact ? "exact" : "gd";
  } else {
    fit["nll"] = fc.nll;
    fit["aic"] = fc.aic;
    fit["accuracy"] = fc.accuracy;
    fit["cv_nll_per_trial"] = fc.cv_nll;
    fit["lapse"] = fc.lapse;
    fit["trials"] = trials;
    fit["participants"] = participants;
    fit["starts"] = choice_options.starts;
    fit["starts_at_best"] = fc.starts_at_best;
  }
  nlohmann::json flags = nlohmann::json::array();
  if (fc.n_at_bound) flags.push_back("n at bound");
  if (fc.scale_at_bound) flags.push_back("scale at bound");
  if (fc.lapse_at_bound && model == FitModel::choice) flags.push_back("lapse at bound");
  for (size_t g = 0; g < fc.not_identified.size(); ++g)
    if (fc.not_identified[g])
      flags.push_back(std::string(to_string(fc.components[g / G])) + " " + groups.names[g % G] + " not identified");
  for (size_t g = 0; g < fc.excluded.size(); ++g)
    if (fc.excluded[g])
      flags.push_back(std::string(to_string(fc.components[g / G])) + " " + groups.names[g % G] + " left out (no difference)");
  fit["flags"] = flags;
  if (noise_ceiling) fit["noise_ceiling"] = *noise_ceiling;
  m.fit = fit.dump();
  return m;
}

FitTable fit_table(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
                   const std::vector<double>& target, const WeightGroups& groups, const TableOptions& opt) {
  const auto t_total = Clock::now();
  FitTable table;
  table.model = FitModel::difference;
  table.pairs = pairs;
  table.target = target;
  table.groups = groups;
  table.options = opt.fit;
  table.samples = opt.samples;
  table.bootstrap = opt.bootstrap;
  table.bootstrap_unit = "pairs";
  table.cross_validated = opt.cross_validate;
  const int threads = std::max(1, opt.fit.threads);
  const int P = static_cast<int>(pairs.size());
  std::vector<FitCell> cells = select_cells(opt.cells);
  CellTables ct(features, pairs, groups, cells, threads);
  table.time.precompute = ct.seconds_precompute;
  table.notes = ct.exclusion_notes(cells);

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

  std::vector<PhaseGroupTable> cell_table(cells.size());
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    FitCell& c = cells[ci];
    c.excluded = ct.excluded(c);
    std::vector<std::vector<double>> warm;
    ct.search_shape(c, cells, [&](const PhaseGroupTable& T) {
      const FitResult r = fit_weights(T, target, {}, inner, warm);
      account(r);
      warm = {r.w};
      return r.sse;
    });
    cell_table[ci] = ct.table(c, c.n, c.scales);
    const FitResult r = fit_weights(cell_table[ci], target, {}, opt.fit, warm);
    account(r);
    c.w = r.w;
    c.c = r.c;
    c.slope = 1.0;
    std::vector<double> d(P);
    for (int p = 0; p < P; ++p) d[p] = predict(cell_table[ci], p, c.w, 0.0);
    agreement_with_d(c, d, target, true);
    c.standardised = standardised_weights(cell_table[ci], r.phase, c.w);
    c.parameters = free_weights(c) + 1 + shape_parameters(c);
    tick();
  }
  table.time.outer_tables = ct.seconds_outer_tables;

  // Leave-one-walker-out CV: refit without walker i's pairs (n and s held at the
  // full fit), predict them. cv_error keeps each pair's mean held-out squared error.
  int W = 0;
  for (const auto& [a, b] : pairs) W = std::max({W, a + 1, b + 1});
  std::vector<std::vector<double>> cv_error(cells.size(), std::vector<double>(P, 0.0));
  if (opt.cross_validate) {
    const auto t1 = Clock::now();
    FitOptions cvo = opt.fit;
    cvo.starts = std::max(10, opt.fit.starts / 50);
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      FitCell& c = cells[ci];
      std::vector<int> held_count(P, 0);
      for (int i = 0; i < W; ++i) {
        std::vector<int> rows, held;
        for (int p = 0; p < P; ++p) (pairs[p].first == i || pairs[p].second == i ? held : rows).push_back(p);
        if (held.empty() || rows.empty()) continue;
        const FitResult r = fit_weights(cell_table[ci], target, rows, cvo, {c.w});
        for (int p : held) {
          const double e = predict(cell_table[ci], p, r.w, r.c) - target[p];
          cv_error[ci][p] += e * e;
          ++held_count[p];
        }
      }
      double sse = 0;
      int count = 0;
      for (int p = 0; p < P; ++p) {
        sse += cv_error[ci][p];
        count += held_count[p];
        if (held_count[p] > 0) cv_error[ci][p] /= held_count[p];
      }
      // Each pair is held out twice (once per walker); the mean covers both.
      c.cv_rmse = count > 0 ? std::sqrt(sse / count) : 0.0;
      tick();
    }
    table.time.cv = seconds_since(t1);
  } else {
    for (size_t ci = 0; ci < cells.size(); ++ci)
      for (int p = 0; p < P; ++p)
        cv_error[ci][p] = std::pow(cells[ci].predicted[p] - target[p], 2);
  }

  table.best = lowest(cells, &FitCell::difference);
  table.best_cv = lowest(cells, &FitCell::cv_rmse);

  const auto t1 = Clock::now();
  // Bootstrap over pairs, every cell on the same resamples: 95 % percentile
  // intervals of each weight (so every table can say which are not identified).
  if (opt.bootstrap > 0 && !cells.empty() && P > 0) {
    Random rng(opt.fit.seed ^ 0x9e3779b97f4a7c15ull);
    std::vector<std::vector<int>> samples(opt.bootstrap);
    for (auto& s : samples)
      for (int k = 0; k < P; ++k) s.push_back(rng.below(P));
    FitOptions bo = opt.fit;
    bo.starts = 5;
    bo.threads = 1;
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      if (!opt.bootstrap_all && static_cast<int>(ci) != table.best) continue;
      FitCell& c = cells[ci];
      std::vector<std::vector<double>> ws(opt.bootstrap);
      parallel_for(opt.bootstrap, threads, [&](int b, int) {
        // Duplicated rows count with their multiplicity in the least-squares fit.
        ws[b] = fit_weights(cell_table[ci], target, samples[b], bo, {c.w}).w;
      });
      weight_intervals(c, ws);
    }
  }
  // Cells against the best by held-out RMSE, resampling walkers: a resampled
  // set keeps each pair of distinct drawn walkers with its multiplicity.
  if (!cells.empty() && W > 1) {
    Random rng(opt.fit.seed ^ 0x51ed2701u);
    const int R = std::max(200, opt.bootstrap);
    std::vector<std::vector<double>> deltas(cells.size());
    for (int b = 0; b < R; ++b) {
      std::vector<int> count(W, 0);
      for (int k = 0; k < W; ++k) ++count[rng.below(W)];
      std::vector<double> mse(cells.size(), 0.0);
      double n = 0;
      for (int p = 0; p < P; ++p) {
        const double m = static_cast<double>(count[pairs[p].first]) * count[pairs[p].second];
        if (m == 0) continue;
        n += m;
        for (size_t ci = 0; ci < cells.size(); ++ci) mse[ci] += m * cv_error[ci][p];
      }
      if (n == 0) continue;
      for (size_t ci = 0; ci < cells.size(); ++ci)
        deltas[ci].push_back(std::sqrt(mse[ci] / n) - std::sqrt(mse[table.best_cv] / n));
    }
    set_deltas(cells, table.best_cv, &FitCell::cv_rmse, deltas);
  }
  table.time.bootstrap = seconds_since(t1);
  tick();
  table.cells = std::move(cells);
  flag_bounds(table);
  table.time.total = seconds_since(t_total);
  return table;
}

namespace {

// The choice data of a table: trials as rows over the shown pairs.
struct ChoiceData {
  PairCounts counts;
  std::vector<ChoiceRow> rows;
  std::vector<int> participant;  // per row
  int participants = 0;
};

ChoiceData choice_data(const ChoiceTrials& trials) {
  ChoiceData d;
  d.counts = count_pairs(trials);
  const int W = static_cast<int>(trials.walkers.size());
  std::vector<int> index(W * W, -1);
  for (size_t p = 0; p < d.counts.pairs.size(); ++p)
    index[d.counts.pairs[p].first * W + d.counts.pairs[p].second] = static_cast<int>(p);
  for (const ChoiceTrial& t : trials.trials) {
    ChoiceRow r;
    for (int j = 0; j < 6; ++j) {
      const int a = t.walkers[kTrialPairs[j][0]], b = t.walkers[kTrialPairs[j][1]];
      r.pair[j] = index[std::min(a, b) * W + std::max(a, b)];
    }
    r.chosen = t.chosen;
    d.rows.push_back(r);
    d.participant.push_back(t.participant);
  }
  d.participants = static_cast<int>(trials.participants.size());
  return d;
}

// Share of trials whose chosen pair is the most probable one (ties share the hit).
double accuracy(const std::vector<ChoiceRow>& rows, const std::vector<double>& d, const std::vector<double>* weight) {
  double hits = 0, n = 0;
  for (size_t t = 0; t < rows.size(); ++t) {
    const double om = weight ? (*weight)[t] : 1.0;
    if (om == 0) continue;
    double m = 1e300;
    for (int p : rows[t].pair) m = std::min(m, d[p]);
    int ties = 0;
    for (int p : rows[t].pair) ties += d[p] == m;
    hits += om * (d[rows[t].pair[rows[t].chosen]] == m ? 1.0 / ties : 0.0);
    n += om;
  }
  return n > 0 ? hits / n : 0.0;
}

// The participants' own ceiling: how often a trial's chosen pair is the pair
// the *other* participants chose most often (lowest D without this participant)
// among its six. No pair-level metric fitted to everyone can be expected to do
// much better.
double agreement_ceiling(const ChoiceData& d) {
  const int P = static_cast<int>(d.counts.pairs.size());
  std::vector<std::vector<int>> shown(d.participants, std::vector<int>(P, 0)), chosen = shown;
  for (size_t t = 0; t < d.rows.size(); ++t)
    for (int j = 0; j < 6; ++j) {
      ++shown[d.participant[t]][d.rows[t].pair[j]];
      chosen[d.participant[t]][d.rows[t].pair[j]] += j == d.rows[t].chosen;
    }
  double hits = 0;
  for (size_t t = 0; t < d.rows.size(); ++t) {
    const int i = d.participant[t];
    std::array<double, 6> rate{};
    for (int j = 0; j < 6; ++j) {
      const int p = d.rows[t].pair[j];
      const double s = d.counts.shown[p] - shown[i][p], c = d.counts.chosen[p] - chosen[i][p];
      rate[j] = s > 0 ? c / s : 1.0 / 6.0;
    }
    const double m = *std::max_element(rate.begin(), rate.end());
    int ties = 0;
    for (double r : rate) ties += r == m;
    hits += rate[d.rows[t].chosen] == m ? 1.0 / ties : 0.0;
  }
  return d.rows.empty() ? 0.0 : hits / d.rows.size();
}

// Calibration: predicted probability of every option of every trial, in ten
// bins, against the observed choice rate.
std::vector<std::array<double, 3>> calibration(const std::vector<ChoiceRow>& rows, const std::vector<double>& d,
                                               double lapse) {
  std::vector<std::array<double, 3>> bins(10, {0.0, 0.0, 0.0});
  for (const ChoiceRow& r : rows) {
    const auto p = choice_probabilities(r, d, lapse);
    for (int j = 0; j < 6; ++j) {
      auto& b = bins[std::min(9, static_cast<int>(p[j] * 10))];
      b[0] += p[j], b[1] += j == r.chosen, b[2] += 1;
    }
  }
  for (auto& b : bins)
    if (b[2] > 0) b[0] /= b[2], b[1] /= b[2];
  return bins;
}

}  // namespace

FitTable fit_choice_table(const std::vector<WalkerFeatures>& features, const ChoiceTrials& trials,
                          const WeightGroups& groups, const TableOptions& opt) {
  const auto t_total = Clock::now();
  const ChoiceData data = choice_data(trials);
  FitTable table;
  table.model = FitModel::choice;
  table.walkers = trials.walkers;
  table.pairs = data.counts.pairs;
  const int P = static_cast<int>(table.pairs.size());
  for (int p = 0; p < P; ++p)
    table.target.push_back(1.0 - static_cast<double>(data.counts.chosen[p]) / data.counts.shown[p]);
  table.groups = groups;
  table.options = opt.fit;
  table.choice_options = opt.choice;
  table.samples = opt.samples;
  table.bootstrap = opt.bootstrap;
  table.bootstrap_unit = "participants";
  table.cross_validated = opt.cross_validate;
  table.trials = static_cast<int>(data.rows.size());
  table.participants = data.participants;
  table.agreement_ceiling = agreement_ceiling(data);
  const int threads = std::max(1, opt.choice.threads);
  std::vector<FitCell> cells = select_cells(opt.cells);
  CellTables ct(features, table.pairs, groups, cells, threads);
  table.time.precompute = ct.seconds_precompute;
  table.notes = ct.exclusion_notes(cells);
  const bool fit_lapse = opt.choice.lapse < 0;

  const int total_steps = static_cast<int>(cells.size()) * (opt.cross_validate ? 2 : 1) + 1;
  int steps = 0;
  auto tick = [&] {
    if (opt.progress) opt.progress(std::min(1.0, static_cast<double>(++steps) / total_steps));
  };
  // The outer searches evaluate a cell ~21 times: few starts each, warm from the
  // previous evaluation's weights (the optimum moves little with n or s).
  ChoiceFitOptions inner = opt.choice;
  inner.starts = std::max(5, opt.choice.starts / 20);
  auto problem = [&](const PhaseGroupTable& T, const FitCell& c) {
    ChoiceProblem pb;
    pb.table = &T;
    pb.rows = &data.rows;
    pb.excluded = c.excluded;
    return pb;
  };

  std::vector<PhaseGroupTable> cell_table(cells.size());
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    FitCell& c = cells[ci];
    c.excluded = ct.excluded(c);
    std::vector<std::vector<double>> warm;
    ct.search_shape(c, cells, [&](const PhaseGroupTable& T) {
      const ChoiceFitResult r = fit_choice(problem(T, c), inner, warm);
      warm = {r.w};
      return r.nll;
    });
    cell_table[ci] = ct.table(c, c.n, c.scales);
    const ChoiceFitResult r = fit_choice(problem(cell_table[ci], c), opt.choice, warm);
    c.w = r.w;
    c.lapse = r.lapse;
    c.lapse_at_bound = fit_lapse && (r.lapse < 1e-6 || r.lapse > opt.choice.lapse_max - 1e-6);
    c.nll = r.nll;
    c.starts_at_best = r.starts_run > 0 ? static_cast<double>(r.starts_at_best) / r.starts_run : 0.0;
    c.parameters = free_weights(c) + (fit_lapse ? 1 : 0) + shape_parameters(c);
    c.aic = 2.0 * c.parameters + 2.0 * c.nll;
    const std::vector<double> d = model_distances(cell_table[ci], c.w);
    c.accuracy = accuracy(data.rows, d, nullptr);
    c.calibration = calibration(data.rows, d, c.lapse);
    agreement_with_d(c, d, table.target, false);
    c.standardised = standardised_weights(cell_table[ci], r.phase, c.w);
    tick();
  }
  table.time.outer_tables = ct.seconds_outer_tables;

  // Participant-held-out CV: refit without participant i (n, s held), score i's
  // trials. held[ci][i] is participant i's held-out NLL sum.
  const int I = data.participants;
  std::vector<int> trials_of(I, 0);
  for (int i : data.participant) ++trials_of[i];
  std::vector<std::vector<double>> held(cells.size(), std::vector<double>(I, 0.0));
  if (opt.cross_validate && I > 1) {
    const auto t1 = Clock::now();
    ChoiceFitOptions cvo = opt.choice;
    cvo.starts = std::max(5, opt.choice.starts / 100);
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      FitCell& c = cells[ci];
      double hits = 0;
      for (int i = 0; i < I; ++i) {
        ChoiceProblem pb = problem(cell_table[ci], c);
        pb.trial_weight.assign(data.rows.size(), 1.0);
        std::vector<double> mine(data.rows.size(), 0.0);
        for (size_t t = 0; t < data.rows.size(); ++t)
          if (data.participant[t] == i) pb.trial_weight[t] = 0.0, mine[t] = 1.0;
        const ChoiceFitResult r = fit_choice(pb, cvo, {c.w});
        const std::vector<double> d = model_distances(cell_table[ci], r.w);
        pb.trial_weight = mine;
        held[ci][i] = choice_nll(pb, d, r.lapse);
        hits += accuracy(data.rows, d, &mine) * trials_of[i];
      }
      double total = 0, se = 0;
      for (int i = 0; i < I; ++i) total += held[ci][i];
      const double mean = total / table.trials;
      // Standard error of the per-trial mean, clustered by participant.
      for (int i = 0; i < I; ++i) se += std::pow(held[ci][i] - trials_of[i] * mean, 2);
      c.cv_nll = mean;
      c.cv_nll_se = std::sqrt(se * I / std::max(1, I - 1)) / table.trials;
      c.cv_accuracy = hits / table.trials;
      tick();
    }
    table.time.cv = seconds_since(t1);
  } else {
    // Without CV the comparisons use each participant's in-sample NLL.
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      cells[ci].cv_nll = cells[ci].nll / std::max(1, table.trials);
      const std::vector<double> d = model_distances(cell_table[ci], cells[ci].w);
      ChoiceProblem pb = problem(cell_table[ci], cells[ci]);
      for (int i = 0; i < I; ++i) {
        pb.trial_weight.assign(data.rows.size(), 0.0);
        for (size_t t = 0; t < data.rows.size(); ++t) pb.trial_weight[t] = data.participant[t] == i;
        held[ci][i] = choice_nll(pb, d, cells[ci].lapse);
      }
    }
  }

  table.best = lowest(cells, &FitCell::aic);
  table.best_cv = lowest(cells, &FitCell::cv_nll);

  const auto t1 = Clock::now();
  // Bootstrap over participants, every cell on the same resamples: a resample
  // counts each drawn participant's trials as often as drawn.
  if (opt.bootstrap > 0 && !cells.empty() && I > 1) {
    Random rng(opt.choice.seed ^ 0x9e3779b97f4a7c15ull);
    std::vector<std::vector<double>> weights(opt.bootstrap);
    for (auto& wt : weights) {
      std::vector<double> count(I, 0.0);
      for (int k = 0; k < I; ++k) count[rng.below(I)] += 1.0;
      for (int i : data.participant) wt.push_back(count[i]);
    }
    ChoiceFitOptions bo = opt.choice;
    bo.starts = 3;
    bo.threads = 1;
    for (size_t ci = 0; ci < cells.size(); ++ci) {
      if (!opt.bootstrap_all && static_cast<int>(ci) != table.best) continue;
      FitCell& c = cells[ci];
      std::vector<std::vector<double>> ws(opt.bootstrap);
      parallel_for(opt.bootstrap, threads, [&](int b, int) {
        ChoiceProblem pb = problem(cell_table[ci], c);
        pb.trial_weight = weights[b];
        ws[b] = fit_choice(pb, bo, {c.w}).w;
      });
      weight_intervals(c, ws);
    }
  }
  // Cells against the best by held-out NLL per trial, resampling participants
  // (paired: the same resample for every cell).
  if (!cells.empty() && I > 1) {
    Random rng(opt.choice.seed ^ 0x51ed2701u);
    const int R = std::max(200, opt.bootstrap);
    std::vector<std::vector<double>> deltas(cells.size());
    for (int b = 0; b < R; ++b) {
      std::vector<int> count(I, 0);
      for (int k = 0; k < I; ++k) ++count[rng.below(I)];
      double n = 0;
      for (int i = 0; i < I; ++i) n += count[i] * trials_of[i];
      std::vector<double> s(cells.size(), 0.0);
      for (size_t ci = 0; ci < cells.size(); ++ci)
        for (int i = 0; i < I; ++i) s[ci] += count[i] * held[ci][i];
      for (size_t ci = 0; ci < cells.size(); ++ci) deltas[ci].push_back((s[ci] - s[table.best_cv]) / n);
    }
    set_deltas(cells, table.best_cv, &FitCell::cv_nll, deltas);
  }
  table.time.bootstrap = seconds_since(t1);
  tick();
  table.cells = std::move(cells);
  flag_bounds(table);
  table.time.total = seconds_since(t_total);
  return table;
}

namespace {

// Every walker must be on the mannequin and have a loop; errors name the input.
Result<std::vector<const Walker*>> resolve_walkers(const StimulusSet& set, const std::vector<std::string>& ids,
                                                   const std::string& file, const std::string& key) {
  std::vector<const Walker*> walkers;
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::string where = key.empty() ? "" : "key " + key + "[" + std::to_string(i) + "]";
    const Walker* w = set.find(ids[i]);
    if (!w) return InputError{file, where, "walker '" + ids[i] + "' is not in the stimulus set '" + set.name + "'"};
    if (w->loop.skeleton.names != mannequin_skeleton().names)
      return InputError{file, where, "walker '" + w->id + "' is not on the mannequin skeleton the weight groups refer to"};
    if (w->loop.frame_count() < 3 || w->loop.frame_rate <= 0)
      return InputError{file, where, "walker '" + w->id + "' has no loop"};
    walkers.push_back(w);
  }
  return walkers;
}

std::vector<WalkerFeatures> features_of(const std::vector<const Walker*>& walkers, int samples, int threads) {
  std::vector<WalkerFeatures> features(walkers.size());
  parallel_for(static_cast<int>(walkers.size()), std::max(1, threads),
               [&](int i, int) { features[i] = compute_features(*walkers[i], samples); });
  return features;
}

}  // namespace

Result<FitTable> fit_paper_table(const StimulusSet& set, const PerceptualMatrix& matrix, const std::string& matrix_file,
                                 const TableOptions& options) {
  const auto t0 = Clock::now();
  auto walkers = resolve_walkers(set, matrix.walkers, matrix_file, "walkers");
  if (!walkers) return walkers.error();
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> target;
  int missing = 0;
  const int W = static_cast<int>(walkers->size());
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
  const std::vector<WalkerFeatures> features = features_of(*walkers, options.samples, options.fit.threads);
  const double tf = seconds_since(t0);
  FitTable t = fit_table(features, pairs, target, mannequin_weight_groups(), options);
  t.walkers = matrix.walkers;
  t.missing_pairs = missing;
  t.noise_ceiling = matrix.noise_ceiling;
  t.stimulus_set_hash = set.hash;
  t.time.features = tf;
  t.time.total += tf;
  return t;
}

Result<FitTable> fit_trials_table(const StimulusSet& set, const ChoiceTrials& trials_in, const std::string& file,
                                  FitModel model, const TableOptions& options) {
  const auto t0 = Clock::now();
  auto walkers = resolve_walkers(set, trials_in.walkers, file, "");
  if (!walkers) return walkers.error();
  const ChoiceTrials& trials = trials_in;
  const PairCounts counts = count_pairs(trials);
  if (counts.pairs.size() < 4) return InputError{file, "", "fewer than 4 walker pairs shown together to fit"};
  const int W = static_cast<int>(walkers->size());
  const int missing = W * (W - 1) / 2 - static_cast<int>(counts.pairs.size());
  const std::vector<WalkerFeatures> features = features_of(*walkers, options.samples, options.choice.threads);
  const double tf = seconds_since(t0);
  FitTable t;
  if (model == FitModel::choice) {
    t = fit_choice_table(features, trials, mannequin_weight_groups(), options);
  } else {
    std::vector<double> target;
    for (size_t p = 0; p < counts.pairs.size(); ++p)
      target.push_back(1.0 - static_cast<double>(counts.chosen[p]) / counts.shown[p]);
    t = fit_table(features, counts.pairs, target, mannequin_weight_groups(), options);
    t.trials = static_cast<int>(trials.trials.size());
    t.participants = static_cast<int>(trials.participants.size());
  }
  t.walkers = trials.walkers;
  t.missing_pairs = missing;
  t.stimulus_set_hash = set.hash;
  t.time.features = tf;
  t.time.total += tf;
  return t;
}

}  // namespace plm
