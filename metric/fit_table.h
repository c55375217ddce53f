#pragma once
// The paper's table (its Figure 5): every component set {angles, positions,
// velocities, all three} × shaping {squared, Manhattan, sigmoid, sigmoid with a
// fitted scale, power n} fitted to a perceptual matrix, with honest
// generalisation (leave-one-walker-out CV) and bootstrap weight intervals.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metric/fit.h"
#include "metric/metric.h"
#include "metric/perceptual_matrix.h"

namespace plm {

struct FitCell {
  std::string name;                   // "angles-sigmoid", "all-power", ...
  std::vector<Component> components;  // 1 or 3
  Shaping shaping = Shaping::squared;
  bool fit_scale = false;             // sigmoid with a fitted scale s
  // Results.
  double n = 1.0;                     // power exponent (power cells)
  std::vector<double> scales;         // per component, x/s (1 unless fitted)
  std::vector<double> w;              // #components·#G weights, component-major
  double c = 0.0;
  double difference = 0, rmse = 0, pearson = 0, spearman = 0, cv_rmse = 0;
  std::vector<double> predicted;      // #pairs model distances
  std::vector<std::array<double, 2>> w_interval;  // bootstrap 95 % intervals (best cell only)
};

struct TableTimings {
  double features = 0, precompute = 0, outer_tables = 0, align = 0, nnls = 0, cv = 0, bootstrap = 0, total = 0;
};

struct FitTable {
  std::vector<std::string> walkers;
  std::vector<std::pair<int, int>> pairs;  // present pairs a<b (walker indices)
  std::vector<double> target;              // #pairs perceived differences
  int missing_pairs = 0;
  std::vector<FitCell> cells;
  int best = 0;     // lowest difference (the paper's choice)
  int best_cv = 0;  // lowest CV RMSE
  std::optional<double> noise_ceiling;
  WeightGroups groups;
  std::string stimulus_set_hash;
  FitOptions options;
  int samples = 100;
  int bootstrap = 0;
  TableTimings time;

  // The fitted metric of a cell, ready to save and load.
  Metric metric(int cell) const;
};

struct TableOptions {
  FitOptions fit;
  int samples = 100;              // N per cycle
  bool cross_validate = true;
  int bootstrap = 200;            // resamples for the best cell (0 = none)
  std::vector<std::string> cells; // only these cell names (empty = all)
  std::function<void(double)> progress;  // fraction done in [0, 1]
};

// The cell list of the table, unfitted.
std::vector<FitCell> table_cells();

// Fits the table for walkers with precomputed features.
//   features  #W, same N;  pairs/target as in FitTable
FitTable fit_table(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
                   const std::vector<double>& target, const WeightGroups& groups, const TableOptions& options);

// Matches the matrix to the set (every matrix walker must be in it; error names
// the walker), drops missing pairs, computes features and fits the table.
Result<FitTable> fit_paper_table(const StimulusSet& set, const PerceptualMatrix& matrix, const std::string& matrix_file,
                                 const TableOptions& options);

}  // namespace plm
