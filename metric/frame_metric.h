#pragma once
// A fitted metric's frame distance compiled for float SIMD kernels: pose
// distance, one pose against many, motion maps as arrays, and the clip
// distance with phase alignment on packed frames (metric/frame_features.h).
// What an animation system calls per frame (docs/metric-runtime.md).
//
// d(a_i, b_j) = Σ_terms Σ_k c_k F(x_k / s), the same sum as Metric's
// (docs/definitions.md), with c_k the term's weight on joint k (the sum of its
// groups' weights), evaluated in float: AVX2 with FMA where the CPU has both
// (picked at run time; power shaping excepted), else SSE2 (Eigen packets). Against the
// double evaluation the relative error is below 1e-6 on random frames and on
// walkers (tests/metric/frame_metric_test.cpp checks 1e-5); for nearly equal
// frames each per-joint difference carries the float rounding of its inputs,
// about 1e-7 of their magnitude. d(a, a) = 0 exactly. Angles: the rotation
// angle of a⁻¹b as in angle_between, exact near 0, with no branch or sqrt
// (FrameFeatures stores unit quaternions).
//
// Part of the runtime: no JSON, no import, baking or fitting.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "metric/frame_features.h"
#include "metric/metric.h"
#include "stimuli/result.h"

namespace plm {

// One term: a component, its shaping F and scale s (and n for power), and a
// weight per joint (>= 0; #J entries).
struct FrameTerm {
  Component component = Component::positions;
  Shaping shaping = Shaping::squared;
  double n = 1.0;
  double scale = 1.0;
  std::vector<double> joint_weights;
};

// Best cyclic phase of two resampled loops (Metric::clip_distance).
struct ClipMatch {
  double distance = 0.0;  // mean frame distance along the best cyclic diagonal
  int phase = 0;          // sample i of a is matched to sample (i + phase) mod N of b
};

// Which instruction set the kernels use: the fastest the CPU has, or SSE2
// (every x86-64 CPU; what the AVX2 kernels are tested against).
enum class FrameKernels { automatic, sse2 };

class FrameMetric {
 public:
  FrameMetric() = default;  // 0 joints, no terms

  // Errors: joints < 0, a weight list of another length, a negative or
  // non-finite weight, scale <= 0, n <= 0 for power.
  static Result<FrameMetric> create(int joints, std::vector<FrameTerm> terms,
                                    FrameKernels kernels = FrameKernels::automatic);
  // The terms of a fitted metric (its groups turned into joint weights), on
  // the metric's skeleton (Metric::joint_names()).
  static Result<FrameMetric> from_metric(const Metric& metric, FrameKernels kernels = FrameKernels::automatic);
  // True when some term runs on the AVX2 kernels.
  bool uses_avx2() const;

  int joints() const { return joints_; }
  const std::vector<FrameTerm>& terms() const { return terms_; }
  // The joints some term weights, ascending. Motion maps, clip distances and
  // FrameIndex compute on these alone when that saves SIMD chunks (the
  // mannequin's nine groups weight 16 of its 21 joints: 2 chunks instead of
  // 3), so their values may differ from distance()'s in the last float bits
  // (another summation order).
  const std::vector<int>& weighted_joints() const { return weighted_; }
  // "" when frames of `f` can be compared, else what does not match.
  std::string mismatch(const FrameFeatures& f) const;

  // d(a_i, b_j); NaN when a frame index is out of range or a block's joint
  // count differs from the metric's.
  float distance(const FrameFeatures& a, int i, const FrameFeatures& b, int j) const;

  // d(a_i, b_j) for j in [begin, end), written to out[j − begin]; false (and
  // nothing written) on a bad index or range or a joint-count mismatch.
  bool distances(const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end, float* out) const;

  // The motion map M(i, j) = d(a_i, b_j), row-major (row i = frame i of a),
  // a.frames() × b.frames() floats, computed in tiles on `threads` workers.
  Result<std::vector<float>> motion_map(const FrameFeatures& a, const FrameFeatures& b, int threads = 1) const;
  // The same into a caller's buffer of exactly a.frames() × b.frames() floats.
  Status motion_map(const FrameFeatures& a, const FrameFeatures& b, std::span<float> out, int threads = 1) const;

  // Clip distance of two loops resampled to the same N samples (pack_features
  // of Metric::prepare): the minimum over the N cyclic phases of the mean
  // frame distance, the first phase on ties (means accumulated in double).
  // Errors: no samples, different sample counts, a joint-count mismatch.
  Result<ClipMatch> clip_distance(const FrameFeatures& a, const FrameFeatures& b) const;

 private:
  struct Kernel;
  using RowFn = void (*)(const Kernel&, const float* a, const float* b, size_t b_step, int count, float* out);
  struct Kernel {
    Component component;
    std::vector<float> weights;  // stride(): c_k with the scale folded in, 0 on padding
    std::vector<int> chunks;     // offsets of the kLanes-joint chunks with a non-zero weight
    float param = 1.0f;          // 1/s (sigmoid), n/2 (power on positions/velocities), n (power on angles)
    int stride = 0;
    RowFn row = nullptr;
    bool avx2 = false;
  };
  friend class FrameIndex;
  void accumulate(const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end, float* out) const;
  // Term t alone (its value as accumulate adds it) for j in [begin, end): a
  // lower bound of the distance, since every term is >= 0 (FrameIndex).
  void term_values(int t, const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end, float* out) const;
  // distance(a, i, b, j) given term t's value there (from term_values):
  // the same sum in the same order, so the same float, without term t's rows.
  float distance_given_term(const FrameFeatures& a, int i, const FrameFeatures& b, int j, int t, float value) const;
  void map_tiles(const FrameFeatures& a, const FrameFeatures& b, float* out, int threads) const;
  // The metric on weighted_ alone, when that has fewer chunks; else this one.
  const FrameMetric& compact() const { return compact_ ? *compact_ : *this; }

  int joints_ = 0;
  std::vector<FrameTerm> terms_;
  std::vector<Kernel> kernels_;
  std::vector<int> weighted_;
  std::shared_ptr<const FrameMetric> compact_;
};

}  // namespace plm
