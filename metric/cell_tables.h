#pragma once
// What every cell of the table shares, whichever objective fits it (the
// paper's least squares on D, or the choice model): one difference bank per
// component, the fixed-shape tables, the cell's table for a shape parameter
// (power n, sigmoid scale s), the search over that parameter, and the weight
// groups that carry no difference between walkers and so cannot be fitted.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "metric/difference_bank.h"
#include "metric/metric.h"

namespace plm {

// One cell of the paper's table (its Figure 5) with what either method fits.
struct FitCell {
  std::string name;                   // "angles-sigmoid", "all-power", ...
  std::vector<Component> components;  // 1 or 3
  Shaping shaping = Shaping::squared;
  bool fit_scale = false;             // sigmoid with a fitted scale s
  // Shape parameters and where their search ended.
  double n = 1.0;                     // power exponent (power cells)
  std::vector<double> scales;         // per component, x/s (1 unless fitted)
  bool n_at_bound = false, scale_at_bound = false;
  // Weights, component-major (#components·#G), and what is known of them.
  std::vector<double> w;
  std::vector<bool> excluded;         // groups without between-walker difference: held at 0
  std::vector<double> standardised;   // share of the variance of the distances over pairs
  std::vector<std::array<double, 2>> w_interval;  // bootstrap 95 % intervals (when bootstrapped)
  std::vector<bool> not_identified;   // interval wider than kNotIdentifiedFactor × weight
  // Agreement with D (both methods): model (calibrated) values per pair.
  double c = 0.0, slope = 1.0;        // D ≈ c + slope·d (difference method: slope 1)
  double difference = 0, rmse = 0, pearson = 0, spearman = 0, cv_rmse = 0;
  std::vector<double> predicted;      // #pairs c + slope·d
  std::vector<double> distance;       // #pairs d (the metric, d ≥ 0)
  // Choice model results (choice method only).
  double lapse = 0.0;
  bool lapse_at_bound = false;
  double nll = 0, aic = 0, accuracy = 0;
  double cv_nll = 0, cv_nll_se = 0, cv_accuracy = 0;  // per trial, participants held out
  std::vector<std::array<double, 3>> calibration;     // bins: mean predicted p, observed rate, count
  double starts_at_best = 0.0;        // share of the final fit's starts that reached its optimum
  // Comparison with the table's best cell (bootstrap of the held-out criterion).
  double delta = 0.0;
  std::array<double, 2> delta_interval{0.0, 0.0};
  int parameters = 0;                 // free parameters (AIC)
};

// A weight is "not identified" when its bootstrap interval is wider than this
// many times its value.
constexpr double kNotIdentifiedFactor = 2.0;

// The cell list of the table, unfitted.
std::vector<FitCell> table_cells();
// Only the cells named (all when names is empty); an unknown name is returned in *unknown.
std::vector<FitCell> select_cells(const std::vector<std::string>& names, std::string* unknown = nullptr);

class CellTables {
 public:
  // features #W (same N); pairs a<b walker indices; cells those to be fitted.
  CellTables(const std::vector<WalkerFeatures>& features, const std::vector<std::pair<int, int>>& pairs,
             const WeightGroups& groups, const std::vector<FitCell>& cells, int threads);

  // The cell's table (#pairs × N phases × #components·#G) for n and
  // per-component scales.
  PhaseGroupTable table(const FitCell& c, double n, const std::vector<double>& scales);

  // Groups (per component of the cell, #components·#G) whose differences at the
  // matched phase are negligible next to the other groups' (see the .cpp).
  std::vector<bool> excluded(const FitCell& c) const;
  // One line per excluded group and component, for the outputs.
  std::vector<std::string> exclusion_notes(const std::vector<FitCell>& cells) const;

  // Searches the cell's shape parameter (power n or sigmoid scale s of a
  // one-component cell) minimising objective(table); sets c.n / c.scales and the
  // at-bound flags. All-three sigmoid-s cells take each component's own scale
  // from `cells` (fitted before). No-op for cells without a parameter.
  void search_shape(FitCell& c, const std::vector<FitCell>& cells,
                    const std::function<double(const PhaseGroupTable&)>& objective);

  double seconds_precompute = 0, seconds_outer_tables = 0;
  // The most memory one component's kept candidate differences may take
  // (the paper's table needs 14 MB; 100 walkers would need 333 MB, and then
  // compute them at every evaluation of the search instead: same values).
  double max_kept_bytes = 256e6;

 private:
  std::vector<std::vector<int>> outer_candidates(const FitCell& c, const std::vector<FitCell>& cells, int K) const;
  // The cell's table at the outer search's candidate phases: from kept_, or
  // from the bank when keeping them would take too much memory.
  PhaseGroupTable candidate_table(const FitCell& c, double n, const std::vector<double>& scales);
  // The parts of a table (one per component of the cell) side by side, flat
  // groups' columns zeroed.
  PhaseGroupTable joined(const FitCell& c, std::vector<PhaseGroupTable> parts) const;
  std::vector<std::unique_ptr<DifferenceBank>> bank_;  // per component (null if unused)
  std::vector<KeptDifferences> kept_;                  // per component: the outer search's candidates
  std::vector<std::vector<int>> candidates_;           // the current search's, per pair
  bool kept_candidates_ = false;                       // whether kept_ holds them
  std::vector<std::vector<PhaseGroupTable>> fixed_;    // per component: squared, manhattan, sigmoid(1)
  std::vector<std::vector<bool>> flat_;                // per component: #G groups without difference
  WeightGroups groups_;
  int threads_ = 1;
};

// Each group's share of the variance over pairs of d_p = Σ_g w_g x_pg (x the
// table's row at each pair's phase): cov(w_g x_g, d) / var(d); the shares sum to 1.
//   rows  pairs to use (empty = all)
std::vector<double> standardised_weights(const PhaseGroupTable& P, const std::vector<int>& phase,
                                         const std::vector<double>& w, const std::vector<int>& rows = {});

// The same for a metric over all pairs of the given walkers (terms × groups, term-major).
std::vector<double> standardised_weights(const Metric& m, const std::vector<WalkerFeatures>& walkers);

}  // namespace plm
