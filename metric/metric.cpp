#include "metric/metric.h"

#include <limits>

#include "metric/clip_alignment.h"
#include "metric/components.h"
#include "metric/features.h"

namespace plm {

const char* to_string(Component c) {
  switch (c) {
    case Component::angles: return "angles";
    case Component::positions: return "positions";
    case Component::velocities: return "velocities";
  }
  return "?";
}

const char* to_string(Shaping s) {
  switch (s) {
    case Shaping::squared: return "squared";
    case Shaping::manhattan: return "manhattan";
    case Shaping::sigmoid: return "sigmoid";
    case Shaping::power: return "power";
  }
  return "?";
}

bool parse_component(const std::string& name, Component& out) {
  for (Component c : {Component::angles, Component::positions, Component::velocities})
    if (name == to_string(c)) return out = c, true;
  return false;
}

bool parse_shaping(const std::string& name, Shaping& out) {
  for (Shaping s : {Shaping::squared, Shaping::manhattan, Shaping::sigmoid, Shaping::power})
    if (name == to_string(s)) return out = s, true;
  return false;
}

namespace {

// Σ_terms of one sample pair; x is scratch of #J.
double sample_distance(const Metric& m, const WalkerFeatures& a, int i, const WalkerFeatures& b, int j,
                       std::vector<double>& x) {
  double d = 0.0;
  for (const MetricTerm& t : m.terms) {
    joint_differences(t.component, a, i, b, j, x.data());
    d += term_distance(t, m.groups, x.data());
  }
  return d;
}

}  // namespace

double Metric::frame_distance(const Walker& a, int frame_a, const Walker& b, int frame_b) const {
  const WalkerFeatures fa = frame_features(a, frame_a);
  const WalkerFeatures fb = frame_features(b, frame_b);
  if (fa.samples == 0 || fb.samples == 0) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> x(fa.rotations[0].size());
  return sample_distance(*this, fa, 0, fb, 0, x);
}

WalkerFeatures Metric::prepare(const Walker& w) const { return compute_features(w, samples_per_cycle); }

double Metric::clip_distance(const Walker& a, const Walker& b) const {
  return clip_distance(prepare(a), prepare(b));
}

double Metric::clip_distance(const WalkerFeatures& a, const WalkerFeatures& b, int* best_phase) const {
  const int n = a.samples;
  if (n == 0 || b.samples != n) return std::numeric_limits<double>::quiet_NaN();
  // One frame-distance matrix, then every phase is a mean along a cyclic diagonal.
  Eigen::MatrixXd D(n, n);
  std::vector<double> x(a.rotations[0].size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) D(i, j) = sample_distance(*this, a, i, b, j, x);
  const PhaseAlignment best = best_cyclic_phase(D);
  if (best_phase) *best_phase = best.phase;
  return best.mean;
}

double Metric::aligned_distance(const WalkerFeatures& a, const WalkerFeatures& b, int phase) const {
  const int n = a.samples;
  if (n == 0 || b.samples != n) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> x(a.rotations[0].size());
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += sample_distance(*this, a, i, b, ((i + phase) % n + n) % n, x);
  return s / n;
}

}  // namespace plm
