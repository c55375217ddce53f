#pragma once
// Data for the runtime metric's tests and benchmarks: random frames, the
// procedural walkers' frames, and the double-precision reference distance
// (the Metric's own evaluation) the float kernels are checked against.
#include <cstdint>
#include <string>
#include <vector>

#include "metric/features.h"
#include "metric/frame_features.h"
#include "metric/frame_metric.h"
#include "metric/metric.h"
#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/random.h"

namespace plm::testing {

// `n` random frames on `joints` joints: unit quaternions uniform on the
// sphere, positions in [-1, 1]³ m, velocities in [-2, 2]³ m/s.
inline WalkerFeatures random_features(int n, int joints, uint64_t seed) {
  Random rng(seed);
  WalkerFeatures f;
  f.samples = n;
  f.rotations.resize(n);
  f.positions.resize(n);
  f.velocities.resize(n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < joints; ++k) {
      Quat q(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian());
      f.rotations[i].push_back(q.normalized());
      f.positions[i].push_back(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
      f.velocities[i].push_back(Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
    }
  return f;
}

// Sample i of f as a one-sample WalkerFeatures.
inline WalkerFeatures sample(const WalkerFeatures& f, int i) {
  WalkerFeatures s;
  s.samples = 1;
  s.rotations = {f.rotations[i]};
  s.positions = {f.positions[i]};
  s.velocities = {f.velocities[i]};
  return s;
}

// The double-precision frame distance of sample i of a and sample j of b,
// through Metric's own evaluation (joint_differences, term_distance).
inline double reference_distance(const Metric& m, const WalkerFeatures& a, int i, const WalkerFeatures& b, int j) {
  return m.aligned_distance(sample(a, i), sample(b, j), 0);
}

// Native frames of a walker's loop as double features, one sample per frame
// (frame_features: the frames Metric::frame_distance compares).
inline WalkerFeatures native_frames(const Walker& w) {
  WalkerFeatures out;
  out.samples = w.loop.frame_count();
  for (int f = 0; f < out.samples; ++f) {
    WalkerFeatures one = frame_features(w, f);
    out.rotations.push_back(one.rotations[0]);
    out.positions.push_back(one.positions[0]);
    out.velocities.push_back(one.velocities[0]);
  }
  return out;
}

// `count` procedural walkers drawn like default21 from successive seeds (the
// first 21 are default21's styles at seed 1, not default21 itself).
inline std::vector<Walker> procedural_walkers(int count, double frame_rate = 120.0, uint64_t first_seed = 1) {
  std::vector<Walker> out;
  for (uint64_t seed = first_seed; static_cast<int>(out.size()) < count; ++seed)
    for (const auto& d : default21_styles(seed)) {
      if (static_cast<int>(out.size()) >= count) break;
      Walker w;
      w.id = "P" + std::to_string(out.size());
      w.loop = generate_gait_loop(d.style, frame_rate);
      w.period = w.loop.frame_count() / w.loop.frame_rate;
      out.push_back(std::move(w));
    }
  return out;
}

// A metric on the mannequin's nine groups with the given terms' weights.
inline Metric metric_of(std::vector<MetricTerm> terms) {
  Metric m;
  m.terms = std::move(terms);
  return m;
}

// Group weights 0.2, 0.4, ..., 1.8 (every group weighted, unequally).
inline std::vector<double> ramp_weights() {
  std::vector<double> w;
  for (int g = 0; g < mannequin_weight_groups().group_count(); ++g) w.push_back(0.2 * (g + 1));
  return w;
}

}  // namespace plm::testing
