#pragma once
// The choice model (docs/definitions.md, "The choice model"): each answered trial shows four
// walkers, so six pairs, and the participant picks one. With d the cell's clip
// distance of a pair (min over phases of P[pair][φ]·w, difference_bank.h),
//   P(pair j) = (1 − λ) · exp(−d_j) / Σ_k exp(−d_k) + λ / 6,
// w ≥ 0 and the lapse rate λ ∈ [0, λ_max]. The scale of w is the inverse
// temperature, so w is identified as it stands; a constant cancels.
//
// For a fixed alignment and λ = 0 the negative log-likelihood is convex in w
// (multinomial logit); with λ > 0 it is convex in λ for fixed w and close to
// convex in w. fit_choice_fixed solves one alignment by projected Newton on
// (w, λ); fit_choice alternates it with the alignment from many starts, as
// fit_weights (fit.h) does for the paper's least-squares objective.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <vector>

#include "metric/difference_bank.h"

namespace plm {

// One trial as the fit sees it: its six pairs as rows of the table (in
// kTrialPairs order, choice_trials.h) and the index of the chosen one.
struct ChoiceRow {
  std::array<int, 6> pair{};
  int chosen = 0;
};

struct ChoiceFitOptions {
  int starts = 100;       // random starts (alignments explored); see ChoiceFitResult::starts_at_best
  uint64_t seed = 1;
  int threads = 2;
  int max_rounds = 100;   // align → solve rounds per start
  int patience = 5;       // rounds without improving a start's own best before it stops
  double lapse = -1.0;    // < 0: fitted in [0, lapse_max]; else held at this value
  double lapse_max = 0.5;
};

// Data of one fit: the trials, a weight per trial (multiplicity: 0 leaves a
// trial out, 2 counts it twice; empty = all 1) and groups held at zero.
struct ChoiceProblem {
  const PhaseGroupTable* table = nullptr;
  const std::vector<ChoiceRow>* rows = nullptr;
  std::vector<double> trial_weight;  // #rows or empty
  std::vector<bool> excluded;        // #G or empty: weights held at 0 (not identifiable)
  double weight(size_t t) const { return trial_weight.empty() ? 1.0 : trial_weight[t]; }
};

struct ChoiceFitResult {
  std::vector<double> w;      // #G, >= 0
  double lapse = 0.0;
  double nll = 0.0;           // at the model's own alignment
  std::vector<int> phase;     // #pairs of the table: best phase under w
  int distinct_alignments = 0;
  int solves = 0;             // fixed-alignment solves
  int newton_iterations = 0;
  // Starts whose path (or a path they joined) reached the best NLL (to 1e-9
  // relative): evidence of whether more starts could find a better optimum.
  int starts_run = 0, starts_at_best = 0;
};

// Fixed alignment: X holds each pair's aligned row (#pairs by G). Starts at
// (w0, lapse0); fit_lapse false holds λ at lapse0.
struct FixedChoiceFit {
  Eigen::VectorXd w;
  double lapse = 0.0;
  double nll = 0.0;
  Eigen::VectorXd gradient;  // ∂NLL/∂w at the solution (KKT: ≥ 0, and 0 where w > 0)
  double lapse_gradient = 0.0;
  int iterations = 0;
};
// max_iterations 0 evaluates at the start (value and gradient) without moving.
FixedChoiceFit fit_choice_fixed(const Eigen::MatrixXd& X, const ChoiceProblem& problem, const Eigen::VectorXd& w0,
                                double lapse0, bool fit_lapse, double lapse_max, int max_iterations = 200);

// NLL of the trials for given per-pair distances (#pairs of the table).
double choice_nll(const ChoiceProblem& problem, const std::vector<double>& pair_distance, double lapse);

// Per-pair model distances min_φ P[p][φ]·w (all pairs of the table).
std::vector<double> model_distances(const PhaseGroupTable& P, const std::vector<double>& w,
                                    std::vector<int>* phase = nullptr);

// The six choice probabilities of row r.
std::array<double, 6> choice_probabilities(const ChoiceRow& row, const std::vector<double>& pair_distance,
                                           double lapse);

ChoiceFitResult fit_choice(const ChoiceProblem& problem, const ChoiceFitOptions& options,
                           const std::vector<std::vector<double>>& warm = {});

}  // namespace plm
