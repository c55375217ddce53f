#pragma once
// A fitted perceptual motion metric (the paper's section 5): a sum of terms,
// each one component (angles, positions, velocities) with a shaping function
// and one weight per joint group. It is a metric: d(a, a) = 0 and d >= 0. The
// fit's calibration to the perceived difference D (D ≈ c + slope·d) is kept
// beside it, never added to a distance. Loaded from and saved to a metric file
// (JSON, docs/plm-fit.md); callable on frames and on clips.
// Part of the runtime (plm_metric_runtime): no JSON library in this header.
#include <string>
#include <vector>

#include "stimuli/mannequin.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

enum class Component { angles, positions, velocities };
enum class Shaping { squared, manhattan, sigmoid, power };

// "angles" / "positions" / "velocities"; parse returns false on unknown names.
const char* to_string(Component c);
const char* to_string(Shaping s);
bool parse_component(const std::string& name, Component& out);
bool parse_shaping(const std::string& name, Shaping& out);

// One term of the metric: Σ_g w_g Σ_{k∈g} F(x_k / scale).
struct MetricTerm {
  Component component = Component::angles;
  Shaping shaping = Shaping::squared;
  double n = 1.0;       // exponent of Shaping::power (unused otherwise)
  double scale = 1.0;   // x is divided by scale before shaping (radians, m or m/s)
  std::vector<double> group_weights;  // #G weights, >= 0
};

// Per-walker features the metric compares, one loop resampled to N samples.
struct WalkerFeatures {
  int samples = 0;                          // N
  std::vector<std::vector<Quat>> rotations; // N by #J parent-relative rotations
  std::vector<std::vector<Vec3>> positions; // N by #J display-frame positions, metres
  std::vector<std::vector<Vec3>> velocities;// N by #J velocities, m/s
};

class Metric {
 public:
  Metric() = default;

  static Result<Metric> load(const std::string& path);  // errors name file and key
  Status save(const std::string& path) const;

  // Weighted frame distance Σ_terms Σ_g w_g Σ_{k∈g} F(x_k) between frame
  // frame_a of a's loop and frame frame_b of b's loop (indices wrap). Positions
  // by FK in the display frame; velocities by periodic central differences at
  // each clip's own frame rate.
  double frame_distance(const Walker& a, int frame_a, const Walker& b, int frame_b) const;

  // Clip distance: both loops resampled to samples() per cycle, the minimum over
  // the N cyclic phase offsets of the mean frame distance (docs/definitions.md).
  double clip_distance(const Walker& a, const Walker& b) const;
  // The same on precomputed features (prepare() once per walker, then compare
  // many pairs cheaply). best_phase, when given, receives the minimising offset.
  double clip_distance(const WalkerFeatures& a, const WalkerFeatures& b, int* best_phase = nullptr) const;
  WalkerFeatures prepare(const Walker& w) const;

  // Mean frame distance at one phase offset φ: (1/N) Σ_i d(a_i, b_{(i+φ) mod N}).
  double aligned_distance(const WalkerFeatures& a, const WalkerFeatures& b, int phase) const;

  // Contents.
  std::vector<MetricTerm> terms;
  // Calibration to the perceived difference: D ≈ calibration_c + calibration_slope·d.
  double calibration_c = 0.0, calibration_slope = 1.0;
  double calibrated(double d) const { return calibration_c + calibration_slope * d; }
  WeightGroups groups = mannequin_weight_groups();
  std::vector<std::string> skeleton_joints;  // joint names; empty = the mannequin
  int samples_per_cycle = 100;               // N
  std::string stimulus_set_hash;             // set the metric was fitted on ("" if none)
  // The fit's summary as the text of a JSON object: difference, rmse,
  // pearson, flags, provenance, ... (informative; plm-fit writes it).
  std::string fit = "{}";

  int samples() const { return samples_per_cycle; }

  // Joint names this metric was defined on (the mannequin's when skeleton_joints is empty).
  std::vector<std::string> joint_names() const;
  // "" when walkers on `skeleton` can be compared, else what does not match.
  std::string skeleton_mismatch(const Skeleton& skeleton) const;
};

}  // namespace plm
