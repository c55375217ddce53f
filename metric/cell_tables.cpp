#include "metric/cell_tables.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "metric/fit.h"
#include "metric/features.h"
#include "stimuli/stopwatch.h"

namespace plm {

namespace {

using Clock = std::chrono::steady_clock;

const std::vector<Component> kAll = {Component::angles, Component::positions, Component::velocities};

// Search ranges of the shape parameters, in log space (both are scale-like).
// Power n spans 0.01 to 4: the small end approaches a log shaping, the large
// end a near-step; sigmoid s spans four decades around the natural unit.
constexpr double kLogNLow = -4.605170185988091, kLogNHigh = 1.3862943611198906;  // ln 0.01, ln 4
constexpr double kLogSLow = -3.0, kLogSHigh = 1.0;                                // log10 s
constexpr int kGridPoints = 7, kGoldenIterations = 12;
// Candidate phases per pair during the outer searches (the final fit uses all).
constexpr int kOuterCandidates = 8;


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

// At the edge of its range: within 2 % of the range's width.
bool at_bound(double x, double lo, double hi) { return x - lo < 0.02 * (hi - lo) || hi - x < 0.02 * (hi - lo); }

// Groups whose Manhattan difference at each pair's matched phase (uniform
// weights over groups) is below 1e-3 of the largest group's, RMS over pairs:
// such a group's column is resampling residue (e.g. a hand rotation that is
// the same function of phase for every walker), and a weight on it would fit
// noise.
std::vector<bool> flat_groups(const PhaseGroupTable& manhattan) {
  const int G = manhattan.groups;
  std::vector<double> ms(G, 0.0);
  const std::vector<double> uniform(G, 1.0);
  for (int p = 0; p < manhattan.pairs; ++p) {
    int phase = 0;
    predict(manhattan, p, uniform, 0.0, &phase);
    const double* r = manhattan.row(p, phase);
    for (int g = 0; g < G; ++g) ms[g] += r[g] * r[g];
  }
  const double top = *std::max_element(ms.begin(), ms.end());
  std::vector<bool> flat(G);
  for (int g = 0; g < G; ++g) flat[g] = ms[g] <= 1e-6 * top;  // RMS ratio 1e-3
  return flat;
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

std::vector<FitCell> select_cells(const std::vector<std::string>& names, std::string* unknown) {
  std::vector<FitCell> all = table_cells(), out;
  for (const std::string& n : names)
    if (std::none_of(all.begin(), all.end(), [&](const FitCell& c) { return c.name == n; })) {
      if (unknown) *unknown = n;
      return {};
    }
  for (FitCell& c : all)
    if (names.empty() || std::find(names.begin(), names.end(), c.name) != names.end()) out.push_back(c);
  // An all-three sigmoid-s cell takes each component's scale from its own cell.
  for (const FitCell& c : std::vector<FitCell>(out))
    if (c.fit_scale && c.components.size() > 1)
      for (FitCell& one : all)
        if (one.fit_scale && one.components.size() == 1 &&
            std::none_of(out.begin(), out.end(), [&](const FitCell& o) { return o.name == one.name; }))
          out.insert(out.begin(), one);
  return out;
}

CellTables::CellTables(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
                       const WeightGroups& groups, const std::vector<FitCell>& cells, int threads)
    : bank_(3), kept_(3), fixed_(3), flat_(3), groups_(groups), threads_(std::max(1, threads)) {
  const auto t0 = Clock::now();
  auto wanted = [&](Component comp) {
    for (const FitCell& c : cells)
      for (Component k : c.components)
        if (k == comp) return true;
    return false;
  };
  const std::vector<ShapeSpec> fixed_shapes = {{Shaping::squared}, {Shaping::manhattan}, {Shaping::sigmoid}};
  for (int k = 0; k < 3; ++k) {
    if (!wanted(kAll[k])) continue;
    bank_[k] = std::make_unique<DifferenceBank>(features, pairs, kAll[k], groups, threads_);
    fixed_[k] = bank_[k]->tables(fixed_shapes);
    flat_[k] = flat_groups(fixed_[k][1]);
  }
  seconds_precompute = seconds_since(t0);
}

std::vector<bool> CellTables::excluded(const FitCell& c) const {
  std::vector<bool> out;
  for (Component k : c.components) {
    const auto& f = flat_[static_cast<int>(k)];
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

std::vector<std::string> CellTables::exclusion_notes(const std::vector<FitCell>& cells) const {
  std::vector<std::string> notes;
  for (int k = 0; k < 3; ++k) {
    bool used = false;
    for (const FitCell& c : cells)
      for (Component comp : c.components) used = used || static_cast<int>(comp) == k;
    if (!used || flat_[k].empty()) continue;
    for (int g = 0; g < groups_.group_count(); ++g)
      if (flat_[k][g])
        notes.push_back(std::string(to_string(kAll[k])) + " of " + groups_.names[g] +
                        ": no difference between walkers at the matched phase (below 1e-3 of the largest group); "
                        "left out of the fit (weight 0)");
  }
  return notes;
}

PhaseGroupTable CellTables::table(const FitCell& c, double n, const std::vector<double>& scales) {
  std::vector<PhaseGroupTable> parts;
  for (size_t t = 0; t < c.components.size(); ++t) {
    const int k = static_cast<int>(c.components[t]);
    const int fixed_index = c.shaping == Shaping::squared ? 0 : c.shaping == Shaping::manhattan ? 1 : 2;
    if (c.shaping != Shaping::power && scales[t] == 1.0) {
      parts.push_back(fixed_[k][fixed_index]);
    } else {
      const auto t1 = Clock::now();
      parts.push_back(bank_[k]->tables({{c.shaping, n, scales[t]}})[0]);
      seconds_outer_tables += seconds_since(t1);
    }
  }
  return joined(c, std::move(parts));
}

PhaseGroupTable CellTables::candidate_table(const FitCell& c, double n, const std::vector<double>& scales) {
  const auto t1 = Clock::now();
  std::vector<PhaseGroupTable> parts;
  for (size_t t = 0; t < c.components.size(); ++t) {
    const int k = static_cast<int>(c.components[t]);
    const std::vector<ShapeSpec> shape = {{c.shaping, n, scales[t]}};
    parts.push_back(kept_candidates_ ? kept_[k].tables(shape)[0] : bank_[k]->tables(shape, candidates_)[0]);
  }
  seconds_outer_tables += seconds_since(t1);
  return joined(c, std::move(parts));
}

PhaseGroupTable CellTables::joined(const FitCell& c, std::vector<PhaseGroupTable> parts) const {
  for (size_t t = 0; t < c.components.size(); ++t) {
    // A flat group's column is zeroed: it then moves neither a fit nor an alignment.
    const auto& flat = flat_[static_cast<int>(c.components[t])];
    PhaseGroupTable& T = parts[t];
    for (int g = 0; g < T.groups; ++g)
      if (flat[g])
        for (size_t i = g; i < T.values.size(); i += T.groups) T.values[i] = 0.0;
  }
  if (parts.size() == 1) return std::move(parts[0]);
  std::vector<const PhaseGroupTable*> ptrs;
  for (const auto& p : parts) ptrs.push_back(&p);
  return concatenate(ptrs);
}

// Phases per pair where a clip distance is likely to be minimal, for the outer
// searches (a 1-D search evaluates many shapes; restricting each pair to K
// candidate phases makes an evaluation K/N as costly). Votes: the argmin of
// each fixed-shape table under uniform, one-hot and the already fitted weights
// of one-component cells; the K most voted, padded with neighbours of the
// winner. The final fit at the chosen parameter uses all N phases, so the
// reported cell is exact.
std::vector<std::vector<int>> CellTables::outer_candidates(const FitCell& cell, const std::vector<FitCell>& cells,
                                                           int K) const {
  std::vector<const PhaseGroupTable*> tables;
  for (Component k : cell.components)
    for (int s = 0; s < 3; ++s) tables.push_back(&fixed_[static_cast<int>(k)][s]);
  std::vector<std::vector<double>> fitted;
  for (const FitCell& o : cells)
    if (!o.w.empty() && o.components.size() == 1) fitted.push_back(o.w);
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

void CellTables::search_shape(FitCell& c, const std::vector<FitCell>& cells,
                              const std::function<double(const PhaseGroupTable&)> & objective) {
  // The candidate phases' differences, kept for the ~20 evaluations of the search.
  auto keep_candidates = [&] {
    const auto t1 = Clock::now();
    candidates_ = outer_candidates(c, cells, kOuterCandidates);
    const DifferenceBank& any = *bank_[static_cast<int>(c.components[0])];
    const double K = candidates_.empty() ? 0.0 : static_cast<double>(candidates_[0].size());
    kept_candidates_ = 4.0 * any.pair_count() * K * any.joints() * any.samples() <= max_kept_bytes;
    if (kept_candidates_)
      for (Component k : c.components) kept_[static_cast<int>(k)].keep(*bank_[static_cast<int>(k)], candidates_);
    seconds_outer_tables += seconds_since(t1);
  };
  if (c.shaping == Shaping::power) {
    // One n for all components of the cell, searched in log n.
    keep_candidates();
    const double ln = grid_then_golden([&](double x) { return objective(candidate_table(c, std::exp(x), c.scales)); },
                                       kLogNLow, kLogNHigh, kGridPoints, kGoldenIterations);
    c.n = std::exp(ln);
    c.n_at_bound = at_bound(ln, kLogNLow, kLogNHigh);
  } else if (c.fit_scale && c.components.size() == 1) {
    keep_candidates();
    const double ls = grid_then_golden(
        [&](double x) { return objective(candidate_table(c, 1.0, {std::pow(10.0, x)})); }, kLogSLow, kLogSHigh,
        kGridPoints, kGoldenIterations);
    c.scales[0] = std::pow(10.0, ls);
    c.scale_at_bound = at_bound(ls, kLogSLow, kLogSHigh);
  } else if (c.fit_scale) {
    // All three: each component keeps the scale its own cell found.
    for (size_t t = 0; t < c.components.size(); ++t)
      for (const FitCell& o : cells)
        if (o.fit_scale && o.components.size() == 1 && o.components[0] == c.components[t]) {
          c.scales[t] = o.scales[0];
          c.scale_at_bound = c.scale_at_bound || o.scale_at_bound;
        }
  }
}

std::vector<double> standardised_weights(const PhaseGroupTable& P, const std::vector<int>& phase,
                                         const std::vector<double>& w, const std::vector<int>& rows_in) {
  std::vector<int> rows = rows_in;
  if (rows.empty())
    for (int p = 0; p < P.pairs; ++p) rows.push_back(p);
  const int G = P.groups;
  const double m = static_cast<double>(rows.size());
  // Contributions t_pg = w_g x_pg and their sum d_p; covariances over pairs.
  std::vector<double> mean_t(G, 0.0), cov(G, 0.0);
  double mean_d = 0.0, var_d = 0.0;
  std::vector<double> d(rows.size(), 0.0);
  for (size_t i = 0; i < rows.size(); ++i) {
    const double* r = P.row(rows[i], phase[rows[i]]);
    for (int g = 0; g < G; ++g) mean_t[g] += w[g] * r[g] / m, d[i] += w[g] * r[g];
    mean_d += d[i] / m;
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const double* r = P.row(rows[i], phase[rows[i]]);
    for (int g = 0; g < G; ++g) cov[g] += (w[g] * r[g] - mean_t[g]) * (d[i] - mean_d);
    var_d += (d[i] - mean_d) * (d[i] - mean_d);
  }
  std::vector<double> share(G, 0.0);
  if (var_d > 0)
    for (int g = 0; g < G; ++g) share[g] = cov[g] / var_d;
  return share;
}

std::vector<double> standardised_weights(const Metric& m, const std::vector<WalkerFeatures>& walkers) {
  // Per pair: the metric's best phase, then each term-group's mean contribution there.
  const int G = m.groups.group_count(), T = static_cast<int>(m.terms.size());
  std::vector<std::vector<double>> contrib;
  for (size_t a = 0; a < walkers.size(); ++a)
    for (size_t b = a + 1; b < walkers.size(); ++b) {
      int phase = 0;
      m.clip_distance(walkers[a], walkers[b], &phase);
      std::vector<double> row(T * G, 0.0);
      for (int t = 0; t < T; ++t)
        for (int g = 0; g < G; ++g) {
          if (m.terms[t].group_weights[g] == 0.0) continue;
          Metric one = m;
          for (int u = 0; u < T; ++u)
            for (int h = 0; h < G; ++h)
              if (u != t || h != g) one.terms[u].group_weights[h] = 0.0;
          row[t * G + g] = one.aligned_distance(walkers[a], walkers[b], phase);
        }
      contrib.push_back(row);
    }
  // The same covariance shares on a one-phase table of contributions (weights 1).
  PhaseGroupTable P;
  P.pairs = static_cast<int>(contrib.size());
  P.phases = 1;
  P.groups = T * G;
  for (const auto& r : contrib) P.values.insert(P.values.end(), r.begin(), r.end());
  return standardised_weights(P, std::vector<int>(P.pairs, 0), std::vector<double>(T * G, 1.0));
}

}  // namespace plm
