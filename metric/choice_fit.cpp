#include "metric/choice_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <unordered_map>

#include "metric/candidate_phases.h"
#include "stimuli/parallel.h"
#include "stimuli/random.h"

namespace plm {

namespace {

// One evaluation of the NLL at fixed alignment: value, gradient and a Hessian
// over θ = (w, λ), exact or its positive semidefinite part (see evaluate).
struct Evaluation {
  double f = 0.0;
  Eigen::VectorXd g;
  Eigen::MatrixXd H;
};

// One trial's softmax terms: s over its six pairs, the log of the chosen
// pair's probability q, and ρ = (1 − λ)s_k / q, the posterior odds that the
// answer was not a lapse.
struct TrialTerms {
  std::array<double, 6> s{};
  double log_q = 0.0, q = 0.0, rho = 1.0;
};

// exp(−(d_p − min d)) per pair, once per evaluation: a trial's softmax then
// needs no exponential of its own (six per trial otherwise).
struct PairExp {
  std::vector<double> e;
  double shift = 0.0;
};

PairExp pair_exponentials(const double* dp, int pairs) {
  PairExp x;
  x.shift = pairs > 0 ? *std::min_element(dp, dp + pairs) : 0.0;
  x.e.resize(pairs);
  for (int p = 0; p < pairs; ++p) x.e[p] = std::exp(-(dp[p] - x.shift));
  return x;
}

TrialTerms trial_terms(const ChoiceRow& r, const double* dp, const PairExp& pe, double lapse) {
  TrialTerms t;
  double z = 0.0, shift = pe.shift;
  for (int j = 0; j < 6; ++j) z += t.s[j] = pe.e[r.pair[j]];
  if (z < 1e-200) {
    // Every pair of this trial far beyond the nearest pair of the study:
    // shift by the trial's own smallest distance so nothing underflows.
    shift = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 6; ++j) shift = std::min(shift, dp[r.pair[j]]);
    z = 0.0;
    for (int j = 0; j < 6; ++j) z += t.s[j] = std::exp(-(dp[r.pair[j]] - shift));
  }
  for (double& s : t.s) s /= z;
  const double sk = t.s[r.chosen];
  if (lapse == 0.0) {
    // Exact even when the chosen pair's probability underflows.
    t.log_q = -(dp[r.pair[r.chosen]] - shift) - std::log(z);
    t.q = sk;
    t.rho = 1.0;
  } else {
    t.q = (1.0 - lapse) * sk + lapse / 6.0;
    t.log_q = std::log(t.q);
    t.rho = (1.0 - lapse) * sk / t.q;
  }
  return t;
}

// Per trial the Hessian in w is Zᵀ C Z, Z the trial's six rows of X and C a
// 6 × 6 matrix: ωρ(diag s − s sᵀ) (the covariance of x under s, PSD) minus
// ωρ(1 − ρ) u uᵀ with u = s − e_k (the lapse's negative curvature). Summed over
// trials, Σ Zᵀ C Z = Xᵀ M X with M a #pairs × #pairs matrix that gathers the
// C's (21 additions per trial into its upper triangle instead of G² work),
// for up to kDensePairs pairs. `psd` drops the lapse's curvature and the w–λ
// coupling: the fallback where the exact Hessian is not positive definite.
constexpr int kDensePairs = 600;
enum class Want { value, exact, psd };

Evaluation evaluate(const Eigen::MatrixXd& X, const ChoiceProblem& pb, const Eigen::VectorXd& w, double lapse,
                    Want want) {
  const int G = static_cast<int>(X.cols()), P = static_cast<int>(X.rows());
  const Eigen::VectorXd dp = X * w;
  const PairExp pe = pair_exponentials(dp.data(), P);
  Evaluation e;
  const auto& rows = *pb.rows;
  const bool derivatives = want != Want::value, dense = P <= kDensePairs, exact = want == Want::exact;
  Eigen::VectorXd alpha, gamma;
  Eigen::MatrixXd M, H;
  if (derivatives) {
    alpha = gamma = Eigen::VectorXd::Zero(P);
    if (dense) M = Eigen::MatrixXd::Zero(P, P);
    else H = Eigen::MatrixXd::Zero(G, G);
  }
  double gl = 0.0, hll = 0.0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Z(6, G);
  Eigen::Matrix<double, 6, 6> C;
  for (size_t t = 0; t < rows.size(); ++t) {
    const double om = pb.weight(t);
    if (om == 0.0) continue;
    const ChoiceRow& r = rows[t];
    const TrialTerms tt = trial_terms(r, dp.data(), pe, lapse);
    e.f -= om * tt.log_q;
    if (!derivatives) continue;
    const double a = om * tt.rho, b = exact ? om * tt.rho * (1.0 - tt.rho) : 0.0;
    // q is floored so a vanishing chosen probability stays finite.
    const double sk = tt.s[r.chosen], dq = 1.0 / 6.0 - sk, q = std::max(tt.q, 1e-300);
    const double c = exact ? om * sk / (6.0 * q * q) : 0.0;
    std::array<double, 6> u;
    for (int j = 0; j < 6; ++j) u[j] = tt.s[j] - (j == r.chosen);
    // ∂/∂w of −log q = −ωρ Zᵀu; the w–λ coupling ω s_k/(6q²) Zᵀu.
    for (int j = 0; j < 6; ++j) alpha[r.pair[j]] -= a * u[j], gamma[r.pair[j]] += c * u[j];
    gl -= om * dq / q;
    hll += om * dq * dq / (q * q);
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) C(i, j) = C(j, i) = a * ((i == j ? tt.s[i] : 0.0) - tt.s[i] * tt.s[j]) - b * u[i] * u[j];
    if (dense) {
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) {
          // Upper triangle of M (pair indices ordered); symmetrised below.
          const int p = std::min(r.pair[i], r.pair[j]), q2 = std::max(r.pair[i], r.pair[j]);
          M(p, q2) += C(i, j);
        }
    } else {
      for (int j = 0; j < 6; ++j) Z.row(j) = X.row(r.pair[j]);
      H.noalias() += Z.transpose() * C * Z;
    }
  }
  if (!derivatives) return e;
  if (dense) {
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    H = X.transpose() * (M * X);
  }
  e.g.resize(G + 1);
  e.g.head(G) = X.transpose() * alpha;
  e.g[G] = gl;
  e.H = Eigen::MatrixXd::Zero(G + 1, G + 1);
  e.H.topLeftCorner(G, G) = H;
  e.H(G, G) = hll;
  if (exact) {
    const Eigen::VectorXd cross = X.transpose() * gamma;
    e.H.block(0, G, G, 1) = cross;
    e.H.block(G, 0, 1, G) = cross.transpose();
  }
  return e;
}

// Newton direction on the free variables: with the exact Hessian where it is
// positive definite there, else with its semidefinite part (psd evaluates it
// on demand), a tiny ridge relative to the diagonal so flat directions do not
// blow up.
template <class Psd>
Eigen::VectorXd newton_direction(const Evaluation& e, const std::vector<int>& free, Psd&& psd) {
  const int n = static_cast<int>(free.size());
  Eigen::VectorXd gF(n);
  for (int a = 0; a < n; ++a) gF[a] = e.g[free[a]];
  Eigen::MatrixXd HF(n, n);
  auto solve = [&](const Eigen::MatrixXd& H, Eigen::VectorXd& d) {
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) HF(a, b) = H(free[a], free[b]);
    const double ridge = 1e-12 * std::max(1e-300, HF.diagonal().cwiseAbs().maxCoeff());
    HF.diagonal().array() += ridge;
    Eigen::LLT<Eigen::MatrixXd> llt(HF);
    if (llt.info() != Eigen::Success) return false;
    d = -llt.solve(gF);
    return true;
  };
  Eigen::VectorXd d;
  if (solve(e.H, d)) return d;
  const Eigen::MatrixXd H_psd = psd();
  if (solve(H_psd, d)) return d;
  // Both failed (numerically singular): a scaled gradient step.
  d.resize(n);
  for (int a = 0; a < n; ++a) d[a] = -gF[a] / std::max(1e-300, std::abs(H_psd(free[a], free[a])));
  return d;
}

}  // namespace

double choice_nll(const ChoiceProblem& pb, const std::vector<double>& dp, double lapse) {
  double f = 0.0;
  const PairExp pe = pair_exponentials(dp.data(), static_cast<int>(dp.size()));
  for (size_t t = 0; t < pb.rows->size(); ++t) {
    const double om = pb.weight(t);
    if (om != 0.0) f -= om * trial_terms((*pb.rows)[t], dp.data(), pe, lapse).log_q;
  }
  return f;
}

std::array<double, 6> choice_probabilities(const ChoiceRow& row, const std::vector<double>& dp, double lapse) {
  const TrialTerms t = trial_terms(row, dp.data(), pair_exponentials(dp.data(), static_cast<int>(dp.size())), lapse);
  std::array<double, 6> p;
  for (int j = 0; j < 6; ++j) p[j] = (1.0 - lapse) * t.s[j] + lapse / 6.0;
  return p;
}

std::vector<double> model_distances(const PhaseGroupTable& P, const std::vector<double>& w, std::vector<int>* phase) {
  std::vector<double> d(P.pairs);
  if (phase) phase->assign(P.pairs, 0);
  for (int p = 0; p < P.pairs; ++p) {
    double best = std::numeric_limits<double>::infinity();
    for (int f = 0; f < P.phases; ++f) {
      const double* r = P.row(p, f);
      double s = 0.0;
      for (int g = 0; g < P.groups; ++g) s += r[g] * w[g];
      if (s < best) {
        best = s;
        if (phase) (*phase)[p] = f;
      }
    }
    d[p] = best;
  }
  return d;
}

FixedChoiceFit fit_choice_fixed(const Eigen::MatrixXd& X, const ChoiceProblem& pb, const Eigen::VectorXd& w0,
                                double lapse0, bool fit_lapse, double lapse_max, int max_iterations) {
  const int G = static_cast<int>(X.cols());
  // θ = (w, λ); bounds w ≥ 0 (excluded groups held at 0), 0 ≤ λ ≤ λ_max.
  Eigen::VectorXd th(G + 1);
  th.head(G) = w0.cwiseMax(0.0);
  th[G] = std::clamp(lapse0, 0.0, fit_lapse ? lapse_max : 1.0);
  std::vector<bool> fixed(G + 1, false);
  for (int g = 0; g < G; ++g)
    if (!pb.excluded.empty() && pb.excluded[g]) fixed[g] = true, th[g] = 0.0;
  fixed[G] = !fit_lapse;
  auto upper = [&](int i) { return i == G ? lapse_max : std::numeric_limits<double>::infinity(); };
  auto project = [&](Eigen::VectorXd x) {
    for (int i = 0; i <= G; ++i) x[i] = fixed[i] ? th[i] : std::clamp(x[i], 0.0, upper(i));
    return x;
  };
  FixedChoiceFit out;
  Evaluation e = evaluate(X, pb, th.head(G), th[G], Want::exact);
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it;
    // Bound-active variables: at a bound with the gradient pushing outward.
    const Eigen::VectorXd pg = th - project(th - e.g);
    const double eps = std::min(1e-9, pg.cwiseAbs().maxCoeff());
    std::vector<int> free;
    for (int i = 0; i <= G; ++i) {
      if (fixed[i]) continue;
      const bool at_low = th[i] <= eps && e.g[i] > 0, at_high = th[i] >= upper(i) - eps && e.g[i] < 0;
      if (!at_low && !at_high) free.push_back(i);
    }
    if (free.empty()) break;
    const Eigen::VectorXd dF =
        newton_direction(e, free, [&] { return evaluate(X, pb, th.head(G), th[G], Want::psd).H; });
    double decrement = 0.0;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(G + 1);
    for (size_t a = 0; a < free.size(); ++a) d[free[a]] = dF[a], decrement -= dF[a] * e.g[free[a]];
    // Converged: the Newton decrement (the NLL still to gain on this face) is
    // at the level of rounding in a sum over trials.
    if (decrement < 1e-15 * std::max(1.0, std::abs(e.f))) break;
    double step = 1.0;
    bool moved = false;
    for (int bt = 0; bt < 50; ++bt, step *= 0.5) {
      const Eigen::VectorXd tn = project(th + step * d);
      const Evaluation en = evaluate(X, pb, tn.head(G), tn[G], Want::value);
      // Armijo along the projected path.
      if (en.f <= e.f + 1e-4 * e.g.dot(tn - th)) {
        moved = en.f < e.f;
        th = tn;
        e = evaluate(X, pb, th.head(G), th[G], Want::exact);
        break;
      }
    }
    if (!moved) break;
  }
  out.w = th.head(G);
  out.lapse = th[G];
  out.nll = e.f;
  out.gradient = e.g.head(G);
  out.lapse_gradient = e.g[G];
  return out;
}

namespace {

// A random non-negative direction, a third of its entries zero (good fits are
// often sparse); excluded groups stay zero.
std::vector<double> random_direction(Random& rng, int G, const std::vector<bool>& excluded) {
  std::vector<double> w(G, 0.0);
  bool any = false;
  for (int g = 0; g < G; ++g) {
    const double u = rng.unit(), e = rng.exponential();
    if ((!excluded.empty() && excluded[g]) || u < 0.33) continue;
    w[g] = e, any = true;
  }
  if (!any)
    for (int g = 0; g < G; ++g)
      if (excluded.empty() || !excluded[g]) w[g] = 1.0;
  return w;
}

struct BestChoiceFit {
  std::mutex mutex;
  ChoiceFitResult result;
  bool set = false;
  bool get(std::vector<double>& w, double& lapse) {
    std::lock_guard<std::mutex> lock(mutex);
    if (set) w = result.w, lapse = result.lapse;
    return set;
  }
  void offer(const std::vector<double>& w, double lapse, double nll) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!set || nll < result.nll) result.w = w, result.lapse = lapse, result.nll = nll, set = true;
  }
};

}  // namespace

ChoiceFitResult fit_choice(const ChoiceProblem& pb, const ChoiceFitOptions& o,
                           const std::vector<std::vector<double>>& warm) {
  const PhaseGroupTable& P = *pb.table;
  const int G = P.groups;
  const bool fit_lapse = o.lapse < 0;
  const double lapse0 = fit_lapse ? std::min(0.05, o.lapse_max) : o.lapse;
  // Only pairs some counted trial shows take part in the alignment.
  std::vector<char> used(P.pairs, 0);
  for (size_t t = 0; t < pb.rows->size(); ++t)
    if (pb.weight(t) != 0.0)
      for (int p : (*pb.rows)[t].pair) used[p] = 1;
  std::vector<int> rows;
  for (int p = 0; p < P.pairs; ++p)
    if (used[p]) rows.push_back(p);
  Random rng(o.seed);
  std::vector<std::vector<double>> starts = warm;
  for (int s = 0; s < o.starts; ++s) starts.push_back(random_direction(rng, G, pb.excluded));
  const int threads = std::max(1, o.threads);
  const CandidatePhases C = candidate_phases(P, threads);
  // Per worker, which start first solved each alignment. A start that reaches
  // an alignment already solved stops: from there it would follow that start's
  // path (the solve is the unique optimum of a convex problem), so it shares
  // that path's outcome. start_best and merged_into give each start's outcome.
  std::vector<std::unordered_map<uint64_t, int>> visited(threads);
  std::vector<double> start_best(starts.size(), std::numeric_limits<double>::infinity());
  std::vector<int> merged_into(starts.size(), -1);
  BestChoiceFit best;
  std::mutex stats_mutex;
  ChoiceFitResult stats;
  parallel_for(static_cast<int>(starts.size()), threads, [&](int s, int t) {
    std::vector<double> w = starts[s];
    if (static_cast<int>(w.size()) != G) return;
    for (int g = 0; g < G; ++g)
      if (!pb.excluded.empty() && pb.excluded[g]) w[g] = 0.0;
    std::vector<int> phase(P.pairs, 0);
    uint64_t h = align(C, rows, w, phase);
    Eigen::MatrixXd X(P.pairs, G);
    auto fill = [&] {
      for (int p = 0; p < P.pairs; ++p) X.row(p) = Eigen::Map<const Eigen::RowVectorXd>(P.row(p, phase[p]), G);
    };
    fill();
    // The start's direction only chooses its first alignment. The solve there
    // (convex for λ = 0) starts from the best weights found so far, which are
    // near the optimum of most alignments, or else at a moderate inverse
    // temperature (a typical pair distance of 1).
    double lapse = lapse0;
    if (!best.get(w, lapse)) {
      double mean = 0.0;
      for (int p : rows) mean += X.row(p).dot(Eigen::Map<const Eigen::VectorXd>(w.data(), G));
      mean /= std::max<size_t>(1, rows.size());
      const bool is_warm = s < static_cast<int>(warm.size());
      if (!is_warm && mean > 0)
        for (double& x : w) x /= mean;
    }
    int solves = 0, iterations = 0, stale = 0;
    double& own_best = start_best[s];
    for (int round = 0; round < o.max_rounds; ++round) {
      const auto [it, added] = visited[t].emplace(h, s);
      if (!added) {
        merged_into[s] = it->second;
        break;
      }
      const FixedChoiceFit f =
          fit_choice_fixed(X, pb, Eigen::Map<const Eigen::VectorXd>(w.data(), G), lapse, fit_lapse, o.lapse_max);
      ++solves;
      iterations += f.iterations;
      w.assign(f.w.data(), f.w.data() + G);
      lapse = f.lapse;
      // The model's own alignment under the new weights, and its NLL there.
      const uint64_t h2 = align(C, rows, w, phase);
      fill();
      const Eigen::VectorXd dp = X * Eigen::Map<const Eigen::VectorXd>(w.data(), G);
      const double nll = choice_nll(pb, std::vector<double>(dp.data(), dp.data() + dp.size()), lapse);
      best.offer(w, lapse, nll);
      const bool improved = nll < own_best * (1 - 1e-12);
      own_best = std::min(own_best, nll);
      if (h2 == h) break;
      h = h2;
      if (improved) stale = 0;
      else if (++stale >= o.patience) break;
    }
    std::lock_guard<std::mutex> lock(stats_mutex);
    stats.solves += solves;
    stats.newton_iterations += iterations;
  });
  ChoiceFitResult r = best.result;
  if (r.w.empty()) r.w.assign(G, 0.0);
  model_distances(P, r.w, &r.phase);
  r.solves = stats.solves;
  r.newton_iterations = stats.newton_iterations;
  for (const auto& v : visited) r.distinct_alignments += static_cast<int>(v.size());
  // Each start's outcome: the best along its own path and along the paths it
  // merged into (a chain; a cycle ends at the start it came from).
  r.starts_run = static_cast<int>(starts.size());
  for (size_t s = 0; s < starts.size(); ++s) {
    double outcome = start_best[s];
    std::vector<char> seen(starts.size(), 0);
    for (int k = merged_into[s]; k >= 0 && !seen[k]; k = merged_into[k]) seen[k] = 1, outcome = std::min(outcome, start_best[k]);
    r.starts_at_best += outcome <= r.nll + 1e-9 * std::max(1.0, std::abs(r.nll));
  }
  return r;
}

}  // namespace plm
