#pragma once
// The paper's table (its Figure 5): every component set {angles, positions,
// velocities, all three} × shaping {squared, Manhattan, sigmoid, sigmoid with a
// fitted scale, power n}, fitted by one of two methods:
//  - difference: the paper's least squares on D = 1 − chosen/shown per pair
//    (fit.h), leave-one-walker-out CV, bootstrap over pairs;
//  - choice: maximum likelihood of the trials' choices (choice_fit.h),
//    participant-held-out CV, bootstrap over participants.
// Both report weights raw and standardised, flag groups left out, weights not
// identified and parameters at the edge of their search.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metric/cell_tables.h"
#include "metric/choice_fit.h"
#include "metric/choice_trials.h"
#include "metric/fit.h"
#include "metric/metric.h"
#include "metric/perceptual_matrix.h"

namespace plm {

enum class FitModel { difference, choice };
const char* to_string(FitModel m);

struct TableTimings {
  double features = 0, precompute = 0, outer_tables = 0, align = 0, nnls = 0, cv = 0, bootstrap = 0, total = 0;
};

struct FitTable {
  FitModel model = FitModel::difference;
  std::vector<std::string> walkers;
  std::vector<std::pair<int, int>> pairs;  // pairs a<b (walker indices) the fit uses
  std::vector<double> target;              // #pairs perceived differences D
  int missing_pairs = 0;
  std::vector<FitCell> cells;
  int best = 0;     // difference: lowest difference (the paper's choice); choice: lowest NLL
  int best_cv = 0;  // lowest held-out criterion (CV RMSE or CV NLL)
  std::optional<double> noise_ceiling;
  std::vector<std::string> notes;          // groups left out, parameters at bound, ...
  WeightGroups groups;
  std::string stimulus_set_hash;
  FitOptions options;
  ChoiceFitOptions choice_options;
  int samples = 100;
  bool cross_validated = false;
  int bootstrap = 0;
  std::string bootstrap_unit;              // "pairs" or "participants"
  // Choice method: the trials and the reference levels of accuracy.
  int trials = 0, participants = 0;
  double chance_nll = 1.791759469228055;   // per trial, log 6
  std::optional<double> agreement_ceiling; // share of trials whose chosen pair is the others' favourite
  TableTimings time;

  // The fitted metric of a cell, ready to save and load.
  Metric metric(int cell) const;
};

struct TableOptions {
  FitOptions fit;
  ChoiceFitOptions choice;
  int samples = 100;              // N per cycle
  bool cross_validate = true;
  int bootstrap = 200;            // resamples (0 = none)
  bool bootstrap_all = true;      // every cell (else the best only)
  std::vector<std::string> cells; // only these cell names (empty = all)
  std::function<void(double)> progress;  // fraction done in [0, 1]
};

// The paper's method for walkers with precomputed features.
//   features  #W, same N;  pairs/target as in FitTable
FitTable fit_table(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
                   const std::vector<double>& target, const WeightGroups& groups, const TableOptions& options);

// The choice method. trials' walker indices refer to features.
FitTable fit_choice_table(const std::vector<WalkerFeatures>& features, const ChoiceTrials& trials,
                          const WeightGroups& groups, const TableOptions& options);

// Matches the matrix to the set (every matrix walker must be in it; error names
// the walker), drops missing pairs, computes features and fits the table.
Result<FitTable> fit_paper_table(const StimulusSet& set, const PerceptualMatrix& matrix, const std::string& matrix_file,
                                 const TableOptions& options);

// The same from trials: `model` difference fits D computed from the trials.
Result<FitTable> fit_trials_table(const StimulusSet& set, const ChoiceTrials& trials, const std::string& trials_file,
                                  FitModel model, const TableOptions& options);

}  // namespace plm
