#include "metric/fit.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <unordered_set>

#include "metric/candidate_phases.h"
#include "metric/nnls.h"
#include "stimuli/parallel.h"
#include "stimuli/random.h"
#include "stimuli/stopwatch.h"

namespace plm {

namespace {

using Clock = std::chrono::steady_clock;

// Σ residual² of c + P[p][phase[p]]·w against target over rows.
double sse_at(const PhaseGroupTable& P, const std::vector<int>& rows, const std::vector<int>& phase,
              const std::vector<double>& w, double c, const std::vector<double>& target) {
  double s = 0.0;
  for (int p : rows) {
    const double* r = P.row(p, phase[p]);
    double d = c;
    for (int g = 0; g < P.groups; ++g) d += r[g] * w[g];
    s += (d - target[p]) * (d - target[p]);
  }
  return s;
}

// NNLS with a free intercept for a fixed alignment.
void solve_fixed(const PhaseGroupTable& P, const std::vector<int>& rows, const std::vector<int>& phase,
                 const std::vector<double>& target, std::vector<double>& w, double& c) {
  const int G = P.groups, m = static_cast<int>(rows.size());
  Eigen::MatrixXd A(m, G + 1);
  Eigen::VectorXd b(m);
  for (int r = 0; r < m; ++r) {
    const double* row = P.row(rows[r], phase[rows[r]]);
    for (int g = 0; g < G; ++g) A(r, g) = row[g];
    A(r, G) = 1.0;
    b[r] = target[rows[r]];
  }
  std::vector<bool> free(G + 1, false);
  free[G] = true;
  const NnlsResult res = nnls(A, b, free);
  for (int g = 0; g < G; ++g) w[g] = res.x[g];
  c = res.x[G];
}

// A random non-negative direction; a third of the entries are zeroed because good fits are often sparse.
std::vector<double> random_weights(Random& rng, int G) {
  std::vector<double> w(G);
  bool any = false;
  for (int g = 0; g < G; ++g) {
    w[g] = rng.unit() < 0.33 ? 0.0 : rng.exponential();
    any = any || w[g] > 0;
  }
  if (!any) w[rng.below(G)] = 1.0;
  return w;
}

struct BestRatioFit {
  std::mutex mutex;
  FitResult result;
  bool set = false;
  void offer(const std::vector<double>& w, double c, const std::vector<int>& phase, double sse) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!set || sse < result.sse) result.w = w, result.c = c, result.phase = phase, result.sse = sse, set = true;
  }
};

// Projected gradient descent (the paper's method) on (w, c) with Armijo backtracking;
// the alignment is recomputed at every evaluation (the objective is piecewise smooth).
void gd_start(const PhaseGroupTable& P, const CandidatePhases& C, const std::vector<int>& rows,
              const std::vector<double>& target, std::vector<double> w, const FitOptions& o,
              const std::vector<double>& col_scale, BestRatioFit& best) {
  const int G = P.groups;
  std::vector<int> phase(P.pairs, 0);
  // Fit a global scale and c to the starting direction so the descent starts near the data.
  align(C, rows, w, phase);
  {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int p : rows) {
      const double* r = P.row(p, phase[p]);
      double d = 0;
      for (int g = 0; g < G; ++g) d += r[g] * w[g];
      sx += d, sy += target[p], sxx += d * d, sxy += d * target[p];
    }
    const double m = static_cast<double>(rows.size());
    const double var = sxx - sx * sx / m;
    const double alpha = var > 0 ? std::max(0.0, (sxy - sx * sy / m) / var) : 0.0;
    for (double& x : w) x *= alpha;
  }
  auto objective = [&](const std::vector<double>& ww, double cc) {
    align(C, rows, ww, phase);
    return sse_at(P, rows, phase, ww, cc, target);
  };
  double c = 0.0;
  {
    double s = 0;
    align(C, rows, w, phase);
    for (int p : rows) {
      const double* r = P.row(p, phase[p]);
      double d = 0;
      for (int g = 0; g < G; ++g) d += r[g] * w[g];
      s += target[p] - d;
    }
    c = s / rows.size();
  }
  double f = objective(w, c);
  double step = 1.0;
  std::vector<double> grad(G), wn(G);
  for (int it = 0; it < o.gd_iterations; ++it) {
    // Gradient at the current alignment, in column-scaled coordinates (u_g = w_g·s_g).
    std::fill(grad.begin(), grad.end(), 0.0);
    double gc = 0.0;
    for (int p : rows) {
      const double* r = P.row(p, phase[p]);
      double d = c;
      for (int g = 0; g < G; ++g) d += r[g] * w[g];
      const double res = d - target[p];
      for (int g = 0; g < G; ++g) grad[g] += 2 * res * r[g];
      gc += 2 * res;
    }
    bool improved = false;
    for (int bt = 0; bt < 40; ++bt) {
      for (int g = 0; g < G; ++g) wn[g] = std::max(0.0, w[g] - step * grad[g] / (col_scale[g] * col_scale[g]));
      const double cn = c - step * gc;
      const double fn = objective(wn, cn);
      if (fn < f) {
        const bool small = f - fn < 1e-12 * std::max(1.0, f);
        w = wn, c = cn, f = fn, improved = !small;
        step *= 2.0;
        break;
      }
      step *= 0.5;
    }
    if (!improved) break;
  }
  align(C, rows, w, phase);
  best.offer(w, c, phase, sse_at(P, rows, phase, w, c, target));
}

}  // namespace

double predict(const PhaseGroupTable& P, int pair, const std::vector<double>& w, double c, int* phase) {
  double best = std::numeric_limits<double>::infinity();
  int at = 0;
  for (int f = 0; f < P.phases; ++f) {
    const double* r = P.row(pair, f);
    double s = 0.0;
    for (int g = 0; g < P.groups; ++g) s += r[g] * w[g];
    if (s < best) best = s, at = f;
  }
  if (phase) *phase = at;
  return c + best;
}

FitResult fit_weights(const PhaseGroupTable& P, const std::vector<double>& target, const std::vector<int>& rows_in,
                      const FitOptions& o, const std::vector<std::vector<double>>& warm) {
  std::vector<int> rows = rows_in;
  if (rows.empty())
    for (int p = 0; p < P.pairs; ++p) rows.push_back(p);
  const int G = P.groups;
  // All starts up front from one seeded stream, so the result does not depend on thread timing.
  Random rng(o.seed);
  std::vector<std::vector<double>> starts = warm;
  for (int s = 0; s < o.starts; ++s) starts.push_back(random_weights(rng, G));
  BestRatioFit best;
  std::mutex stats_mutex;
  FitResult stats;
  const int threads = std::max(1, o.threads);
  std::vector<std::unordered_set<uint64_t>> visited(threads);
  std::vector<double> col_scale(G, 1.0);
  if (o.method == FitMethod::gd) {
    // Column scales (RMS over pairs at phase 0) precondition the descent.
    for (int g = 0; g < G; ++g) {
      double s = 0;
      for (int p : rows) s += P.row(p, 0)[g] * P.row(p, 0)[g];
      col_scale[g] = std::sqrt(s / rows.size()) + 1e-12;
    }
  }
  const CandidatePhases candidates = candidate_phases(P, threads);
  parallel_for(static_cast<int>(starts.size()), threads, [&](int s, int t) {
    if (o.method == FitMethod::gd) {
      gd_start(P, candidates, rows, target, starts[s], o, col_scale, best);
      return;
    }
    std::vector<double> w = starts[s];
    if (static_cast<int>(w.size()) != G) return;
    double c = 0.0;
    std::vector<int> phase(P.pairs, 0);
    double ta = 0, tn = 0;
    int solves = 0, stale = 0;
    double start_best = std::numeric_limits<double>::infinity();
    auto t0 = Clock::now();
    uint64_t h = align(candidates, rows, w, phase);
    ta += seconds_since(t0);
    // Alternate: the alignment fixes a linear problem; its solution moves the alignment.
    // A start that reaches an alignment this worker has seen continues a known path: stop.
    for (int round = 0; round < o.max_rounds; ++round) {
      if (!visited[t].insert(h).second) break;
      t0 = Clock::now();
      solve_fixed(P, rows, phase, target, w, c);
      tn += seconds_since(t0);
      ++solves;
      t0 = Clock::now();
      const uint64_t h2 = align(candidates, rows, w, phase);
      ta += seconds_since(t0);
      const double sse = sse_at(P, rows, phase, w, c, target);
      best.offer(w, c, phase, sse);
      if (h2 == h) break;
      h = h2;
      // Near a fixed point the alignment can wander among equally good ones: stop a
      // start after a few rounds without improving its own best.
      if (sse < start_best * (1 - 1e-12)) start_best = sse, stale = 0;
      else if (++stale >= o.patience) break;
    }
    std::lock_guard<std::mutex> lock(stats_mutex);
    stats.seconds_align += ta;
    stats.seconds_nnls += tn;
    stats.nnls_solves += solves;
  });
  FitResult r = best.result;
  if (r.w.empty()) r.w.assign(G, 0.0), r.phase.assign(P.pairs, 0);
  // Phases of every pair of the table (also those left out of rows) under the final weights.
  for (int p = 0; p < P.pairs; ++p) predict(P, p, r.w, r.c, &r.phase[p]);
  r.seconds_align = stats.seconds_align;
  r.seconds_nnls = stats.seconds_nnls;
  r.nnls_solves = stats.nnls_solves;
  for (const auto& v : visited) r.distinct_alignments += static_cast<int>(v.size());
  return r;
}

}  // namespace plm
