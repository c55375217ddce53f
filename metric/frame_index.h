#pragma once
// Nearest frames of a motion database under a fitted metric: the query of
// motion matching and clip retrieval (docs/metric-runtime.md).
//
// The result is exact for the metric's float evaluation (FrameMetric): the k
// frames a full scan of the metric's frame distance would return, nearest
// first, equal distances in database order. Which terms prune the search:
//   * positions and velocities, squared shaping: the term is a weighted
//     Euclidean distance of the stacked joint coordinates; the index projects
//     them onto their principal directions and bounds the distance from below
//     by the projected distance plus the difference of the residual norms;
//   * positions and velocities, Manhattan shaping: Σ_k c_k x_k ≥
//     √(Σ_k c_k² x_k²), the same bound on coordinates scaled by c_k;
//   * angles, squared or Manhattan shaping: the same bounds on the entries of
//     q qᵀ (equal for q and −q), since θ ≥ 2 sin(θ/2) = √2·|q qᵀ − q' q'ᵀ|;
//   * sigmoid and power terms have no bound of their own: a metric of only
//     such terms is a full scan (still exact);
//   * the screen: in a metric of several terms, the term of largest mean
//     value (estimated at build) is computed exactly, and alone, for the
//     frames the bounds keep; since no term exceeds the distance it is part
//     of, it plus the other terms' bounds rules out most of the rest before
//     their full distance (a sigmoid angle term is then paid only for
//     frames still in the running).
// The database is kept sorted by the first principal coordinate of the bound
// whose first coordinate separates frames most, and a query walks outward
// from its own, a block of 64 frames at a time, until that coordinate alone
// rules out the rest. Pruning pays when the frames have structure (walks:
// most frames are far from any one pose); on unstructured data the query
// gives up walking and screens the rest in memory order.
//
// Part of the runtime: no JSON, no import, baking or fitting.
#include <cstdint>
#include <string>
#include <vector>

#include "metric/frame_features.h"
#include "metric/frame_metric.h"
#include "stimuli/result.h"

namespace plm {

struct FrameMatch {
  int frame = 0;          // index of the frame in the database as given to build()
  float distance = 0.0f;  // d(query, frame) under the index's metric
};

struct FrameIndexOptions {
  // false: every query evaluates every frame (the reference the pruning is
  // tested against; the same results).
  bool prune = true;
  int projection_dims = 8;  // principal directions per bound (>= 1; fewer if the term has fewer coordinates)
};

// What one query did (for benchmarks and tests of the pruning).
struct FrameQueryStats {
  int evaluated = 0;  // frames whose full distance was computed
  int bounded = 0;    // frames whose lower bound was computed
  int screened = 0;   // frames whose screen term was computed (a cheaper, tighter bound)
  int coarse = 0;     // frames whose coarse bound (one byte per coordinate) was computed
};

class FrameIndex {
 public:
  FrameIndex() = default;  // empty

  // Indexes `database` (any number of frames, 0 included) under `metric`.
  // Error: the database's joint count is not the metric's, projection_dims < 1.
  static Result<FrameIndex> build(FrameMetric metric, FrameFeatures database, FrameIndexOptions options = {});

  int size() const { return static_cast<int>(original_.size()); }
  const FrameMetric& metric() const { return metric_; }
  // The terms whose bounds prune the search, e.g. "positions squared,
  // velocities squared"; "" when every query is a full scan.
  std::string pruning_terms() const;

  // The min(k, size()) frames nearest to frame `frame` of `query`, nearest
  // first, ties by lower database index; none for an empty database.
  // Errors: k < 1, a frame index outside the query block, a query whose joint
  // count is not the metric's. Safe to call from several threads at once.
  Result<std::vector<FrameMatch>> nearest(const FrameFeatures& query, int frame, int k,
                                          FrameQueryStats* stats = nullptr) const;

 private:
  // One lower bound: the coordinates e_d = scale_d · feature_d (· feature'_d
  // for the entries of q qᵀ) of the squared, or of the Manhattan, terms.
  struct Bound {
    bool squared = true;  // contributes L (squared terms) or √L (Manhattan terms)
    // Per coordinate: 0 rotations / 1 positions / 2 velocities, the float
    // offset in the frame's rows, a second offset (rotations) or −1, the scale.
    std::vector<int> component, offset, second;
    std::vector<double> scale;
    double magnitude = 0.0;       // max over the database of |e|
    int dims = 0;                 // m principal directions
    std::vector<double> mean;     // D
    std::vector<double> basis;    // D × m, column-major
    double radius = 0.0;          // max over the database of |e − mean|
    // Per block of kBlock frames (sorted order), contiguous: the m
    // projections y_d then the residual norm |e − mean − basis·y|, kBlock
    // floats each (the last block zero-padded). A query reads one block
    // record in one stream, not m + 1 arrays (and their cache misses).
    std::vector<float> blocks;
    std::vector<int> terms;  // the metric's terms it bounds
    // The coarse copy of every frame's e (metric/coarse_codes.h), sorted
    // order: code_bytes per frame, each frame's |c|² and residual, the grid.
    int code_bytes = 0;           // 0: no coarse copy (too many coordinates)
    std::vector<uint8_t> codes;
    std::vector<int32_t> code_norms;
    std::vector<float> code_residual;
    std::vector<double> code_low;
    double code_step = 1.0;
  };
  static constexpr int kBlock = 64;  // frames per bound block
  void embed(const Bound& b, const FrameFeatures& f, int frame, double* e) const;
  // Build steps: which bound orders the walk (y, residual: per bound, as built)
  // and which term screens the blocks the bounds mostly keep.
  void order_bounds(std::vector<std::vector<float>>& y, std::vector<std::vector<float>>& residual);
  void pick_screen_term(const FrameFeatures& database);
  void build_codes(Bound& b, const FrameFeatures& sorted) const;

  FrameMetric metric_;
  FrameFeatures frames_;        // the database in sorted order
  std::vector<int> original_;   // sorted position → index as given
  std::vector<float> key_;      // the first bound's first projection per frame, sorted ascending
  std::vector<Bound> bounds_;   // empty: full scans
  std::vector<std::string> bound_terms_;
  int unbounded_terms_ = 0;  // sigmoid and power terms (no bound of their own)
  int screen_term_ = -1;   // the term computed first on blocks the bounds mostly keep (-1: none)
  int screen_bound_ = -1;  // the bound that holds it (-1: none)
};

}  // namespace plm
