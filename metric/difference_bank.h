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

// Per-joint differences of every pair at every phase for one component,
// computed from the walkers' features whenever a table asks (float, vectorised
// over samples). Nothing of size #pairs·N²·#J is kept: for the paper's table
// that would be 176 MB a component, and writing fresh memory cost more than
// computing the differences again (measured: docs/plm-fit.md).
class DifferenceBank {
 public:
  DifferenceBank(const std::vector<WalkerFeatures>& walkers, std::vector<std::pair<int, int>> pairs,
                 Component component, const WeightGroups& groups, int threads);

  // Tables for several shapes in one pass over the differences.
  //   phases  empty = all N phases; else #pairs lists of equal length K: the
  //           table then has K "phases", entry q of pair p being phase phases[p][q]
  std::vector<PhaseGroupTable> tables(const std::vector<ShapeSpec>& shapes,
                                      const std::vector<std::vector<int>>& phases = {}) const;

  int pair_count() const { return static_cast<int>(pairs_.size()); }
  int samples() const { return samples_; }
  int joints() const { return joints_; }
  int threads() const { return threads_; }
  const WeightGroups& groups() const { return groups_; }

  // x_k(a_i, b_{i+φ}) of one pair for every sample i: distances (m, m/s) or
  // angles (rad), from points_ or rotations_. `d` holds at least
  // samples + kernels::kLanes floats.
  void differences_at_phase(int pair, int k, int phi, float* d) const;

 private:
  const std::vector<WalkerFeatures>& walkers_;
  std::vector<std::pair<int, int>> pairs_;
  Component component_;
  WeightGroups groups_;
  int threads_ = 1;
  int samples_ = 0;
  int joints_ = 0;
  // Per walker, the component's points as float [k][xyz][2N]: samples twice
  // over, so sample i + φ of b is contiguous for every phase φ.
  std::vector<std::vector<float>> points_;
  // Per walker, the rotations as [k][wxyz][axis_] (2N samples and kLanes of
  // zero padding): the angle kernel reads kLanes samples at a time. Double:
  // near-equal quaternions rounded to float would lose angles of a few µrad.
  std::vector<std::vector<double>> rotations_;
  size_t axis_ = 0;
};

// A bank's differences at K fixed phases a pair, kept as float
// [pair][q][k][i] (4·K·#J·N bytes a pair): an outer search evaluates about 20
// shapes on the same candidate phases, and then computes each difference
// once, not 20 times (an angle costs more than its shaping). keep() reuses
// the memory of the previous keep.
class KeptDifferences {
 public:
  //   phases  #pairs lists of equal length K (as for DifferenceBank::tables)
  void keep(const DifferenceBank& bank, const std::vector<std::vector<int>>& phases);

  // Equal bit for bit to bank.tables(shapes, phases) of the last keep().
  std::vector<PhaseGroupTable> tables(const std::vector<ShapeSpec>& shapes) const;

 private:
  const DifferenceBank* bank_ = nullptr;
  int phases_ = 0;
  std::vector<float> x_;
};

}  // namespace plm
