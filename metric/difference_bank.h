#pragma once
// What the fit precomputes: for every pair (a, b), phase φ and weight group g,
// P[pair][φ][g] = (1/N) Σ_i Σ_{k∈g} F(x_k(a_i, b_{(i+φ) mod N})). With P, the
// clip distance under weights w is c + min_φ P[pair][φ]·w, and a fit under a
// fixed alignment is a small dense least-squares problem.
#include <utility>
#include <vector>

#include "metric/metric.h"

namespace plm {

// P for one component and shaping (or several concatenated along g).
struct PhaseGroupTable {
  int pairs = 0, phases = 0, groups = 0;
  std::vector<double> values;  // pairs * phases * groups, row-major
  const double* row(int pair, int phase) const {
    return values.data() + (static_cast<size_t>(pair) * phases + phase) * groups;
  }
};

// Stacks tables of the same pairs and phases along the group axis (e.g. all
// three components: 3 × 9 = 27 columns).
PhaseGroupTable concatenate(const std::vector<const PhaseGroupTable*>& parts);

// A shaping function with its parameters.
struct ShapeSpec {
  Shaping shaping = Shaping::squared;
  double n = 1.0;
  double scale = 1.0;
};

// Per-joint differences of every pair at every phase for one component. When
// `store` is true it keeps x as float ([pair][φ][k][i]; 4·N²·#J bytes per pair)
// so that tables for new shapes (power n, sigmoid scale) need no pass over the
// features; otherwise tables() recomputes the differences from the features.
class DifferenceBank {
 public:
  DifferenceBank(const std::vector<WalkerFeatures>& walkers, std::vector<std::pair<int, int>> pairs,
                 Component component, const WeightGroups& groups, bool store, int threads);

  // Tables for several shapes in one pass over the differences.
  //   phases  empty = all N phases; else #pairs lists of equal length K: the
  //           table then has K "phases", entry q of pair p being phase phases[p][q]
  std::vector<PhaseGroupTable> tables(const std::vector<ShapeSpec>& shapes,
                                      const std::vector<std::vector<int>>& phases = {}) const;

  int pair_count() const { return static_cast<int>(pairs_.size()); }
  int samples() const { return samples_; }
  bool stored() const { return !x_.empty(); }

 private:
  // Without stored x: the differences straight from the packed features,
  // phase by phase, vectorised over samples (float).
  std::vector<PhaseGroupTable> tables_from_features(const std::vector<ShapeSpec>& shapes,
                                                    const std::vector<std::vector<int>>& phases) const;
  // x_k(a_i, b_{i+φ}) of one pair for every sample i: distances (m, m/s) or
  // angles (rad), from points_ or rotations_. `d` holds at least
  // samples + kernels::kLanes floats.
  void differences_at_phase(int pair, int k, int phi, float* d) const;

  const std::vector<WalkerFeatures>& walkers_;
  std::vector<std::pair<int, int>> pairs_;
  Component component_;
  WeightGroups groups_;
  int threads_ = 1;
  int samples_ = 0;
  int joints_ = 0;
  std::vector<float> x_;
  // Per walker, the component's points as float [k][xyz][2N]: samples twice
  // over, so sample i + φ of b is contiguous for every phase φ.
  std::vector<std::vector<float>> points_;
  // Per walker, the rotations as [k][wxyz][axis_] (2N samples and kLanes of
  // zero padding): the angle kernel reads kLanes samples at a time. Double:
  // near-equal quaternions rounded to float would lose angles of a few µrad.
  std::vector<std::vector<double>> rotations_;
  size_t axis_ = 0;
};

}  // namespace plm
