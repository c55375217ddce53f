#pragma once
// Fitting the weights of a metric to perceived differences, on a precomputed
// phase-group table P (difference_bank.h). The model for pair p is
//   d_p(w, c) = c + min_φ P[p][φ]·w,   w ≥ 0, c free,
// and the objective the L2 norm of d − D over the pairs used.
#include <cstdint>
#include <vector>

#include "metric/difference_bank.h"

namespace plm {

enum class FitMethod { exact, gd };

struct FitOptions {
  FitMethod method = FitMethod::exact;
  int starts = 1000;        // random starts
  uint64_t seed = 1;        // recorded in the output; same seed, same fit
  int threads = 2;          // workers over starts
  int max_rounds = 100;     // exact: align → NNLS rounds per start
  int patience = 5;         // exact: stop a start after this many rounds without improving it
  int gd_iterations = 300;  // gd: projected gradient steps per start
};

struct FitResult {
  std::vector<double> w;   // #G weights >= 0
  double c = 0.0;          // free intercept
  std::vector<int> phase;  // #pairs best phase under (w, c) (all pairs of the table)
  double sse = 0.0;        // Σ residual² over the pairs used
  int distinct_alignments = 0;  // exact: alignments visited over all starts
  int nnls_solves = 0;
  double seconds_align = 0.0, seconds_nnls = 0.0;
};

// c + min_φ P[pair][φ]·w; the minimising φ in *phase when given.
double predict(const PhaseGroupTable& P, int pair, const std::vector<double>& w, double c, int* phase = nullptr);

// Fits w ≥ 0 and c to target over `rows` (indices into the table's pairs; empty
// = all). warm: extra starting weight vectors tried before the random ones.
//   target  #pairs perceived differences (entries outside rows ignored)
FitResult fit_weights(const PhaseGroupTable& P, const std::vector<double>& target, const std::vector<int>& rows,
                      const FitOptions& options, const std::vector<std::vector<double>>& warm = {});

}  // namespace plm
