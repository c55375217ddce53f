#include "metric/difference_bank.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "metric/components.h"
#include "metric/float_kernels.h"
#include "stimuli/parallel.h"
#include "metric/shaping.h"

namespace plm {

PhaseGroupTable concatenate(const std::vector<const PhaseGroupTable*>& parts) {
  PhaseGroupTable out;
  if (parts.empty()) return out;
  out.pairs = parts[0]->pairs;
  out.phases = parts[0]->phases;
  for (const auto* p : parts) out.groups += p->groups;
  out.values.resize(static_cast<size_t>(out.pairs) * out.phases * out.groups);
  for (int q = 0; q < out.pairs; ++q)
    for (int f = 0; f < out.phases; ++f) {
      double* dst = out.values.data() + (static_cast<size_t>(q) * out.phases + f) * out.groups;
      for (const auto* p : parts) {
        const double* src = p->row(q, f);
        for (int g = 0; g < p->groups; ++g) *dst++ = src[g];
      }
    }
  return out;
}

DifferenceBank::DifferenceBank(const std::vector<WalkerFeatures>& walkers, std::vector<std::pair<int, int>> pairs,
                               Component component, const WeightGroups& groups, bool store, int threads)
    : walkers_(walkers), pairs_(std::move(pairs)), component_(component), groups_(groups), threads_(threads) {
  if (walkers_.empty()) return;
  samples_ = walkers_[0].samples;
  joints_ = samples_ > 0 ? static_cast<int>(walkers_[0].rotations[0].size()) : 0;
  const int n = samples_;
  // Samples twice over (sample i + φ of b is contiguous for every φ) and a
  // chunk of padding, so the kernels read whole chunks from any start.
  axis_ = 2 * static_cast<size_t>(n) + kernels::kLanes;
  if (component_ == Component::angles) {
    rotations_.resize(walkers_.size());
    for (size_t w = 0; w < walkers_.size(); ++w) {
      std::vector<double>& out = rotations_[w];
      out.assign(static_cast<size_t>(joints_) * 4 * axis_, 0.0);
      for (int k = 0; k < joints_; ++k)
        for (int i = 0; i < 2 * n; ++i) {
          const Quat& q = walkers_[w].rotations[i % n][k];
          const double c[4] = {q.w(), q.x(), q.y(), q.z()};
          for (int e = 0; e < 4; ++e) out[(static_cast<size_t>(k) * 4 + e) * axis_ + i] = c[e];
        }
    }
  } else {
    points_.resize(walkers_.size());
    for (size_t w = 0; w < walkers_.size(); ++w) {
      const auto& pts = component_ == Component::positions ? walkers_[w].positions : walkers_[w].velocities;
      std::vector<float>& out = points_[w];
      out.assign(static_cast<size_t>(joints_) * 3 * axis_, 0.0f);
      for (int k = 0; k < joints_; ++k)
        for (int c = 0; c < 3; ++c)
          for (int i = 0; i < 2 * n; ++i)
            out[(static_cast<size_t>(k) * 3 + c) * axis_ + i] = static_cast<float>(pts[i % n][k][c]);
    }
  }
  if (!store) return;
  // Stored: x[pair][φ][k][i] for the outer searches' repeated tables.
  const size_t block = static_cast<size_t>(n) * n * joints_;
  x_.resize(block * pairs_.size());
  parallel_for(pair_count(), threads_, [&](int p, int) {
    std::vector<float> d(static_cast<size_t>(n) + kernels::kLanes);
    float* dst = x_.data() + block * p;
    for (int phi = 0; phi < n; ++phi)
      for (int k = 0; k < joints_; ++k) {
        differences_at_phase(p, k, phi, d.data());
        std::copy(d.begin(), d.begin() + n, dst + (static_cast<size_t>(phi) * joints_ + k) * n);
      }
  });
}

void DifferenceBank::differences_at_phase(int pair, int k, int phi, float* d) const {
  const int n = samples_;
  if (component_ == Component::angles) {
    const double* a = rotations_[pairs_[pair].first].data() + 4 * static_cast<size_t>(k) * axis_;
    const double* b = rotations_[pairs_[pair].second].data() + 4 * static_cast<size_t>(k) * axis_ + phi;
    // θ of kLanes samples at a time (the tail chunk reads the padding).
    for (int i = 0; i < n; i += kernels::kLanes)
      Eigen::Map<kernels::Chunk>(d + i) =
          kernels::rotation_angles_squared(a + i, b + i, static_cast<int>(axis_)).sqrt().cast<float>();
    return;
  }
  using Map = Eigen::Map<const Eigen::ArrayXf>;
  const float* a = points_[pairs_[pair].first].data() + 3 * static_cast<size_t>(k) * axis_;
  const float* b = points_[pairs_[pair].second].data() + 3 * static_cast<size_t>(k) * axis_ + phi;
  Eigen::Map<Eigen::ArrayXf>(d, n) = ((Map(a, n) - Map(b, n)).square() + (Map(a + axis_, n) - Map(b + axis_, n)).square() +
                                      (Map(a + 2 * axis_, n) - Map(b + 2 * axis_, n)).square())
                                         .sqrt();
}

namespace {

// u ← F(u / scale) for a shaping, elementwise.
void shape_in_place(Eigen::ArrayXf& u, const ShapeSpec& sh) {
  if (sh.scale != 1.0) u *= static_cast<float>(1.0 / sh.scale);
  switch (sh.shaping) {
    case Shaping::squared: u = u * u; break;
    case Shaping::manhattan: break;
    case Shaping::sigmoid: u = u / (1.0f + u); break;
    // uⁿ = exp(n·log u); log 0 = −inf gives exactly 0.
    case Shaping::power: u = (u.log() * static_cast<float>(sh.n)).exp(); break;
  }
}

PhaseGroupTable zero_table(int pairs, int phases, int groups) {
  PhaseGroupTable t;
  t.pairs = pairs, t.phases = phases, t.groups = groups;
  t.values.assign(static_cast<size_t>(pairs) * phases * groups, 0.0);
  return t;
}

// A joint may sit in several groups (labs can overlap groups); list them per joint.
std::vector<std::vector<int>> groups_of_joints(const WeightGroups& groups, int joints) {
  std::vector<std::vector<int>> out(joints);
  for (int g = 0; g < groups.group_count(); ++g)
    for (int k : groups.joints[g]) out[k].push_back(g);
  return out;
}

}  // namespace

std::vector<PhaseGroupTable> DifferenceBank::tables_from_features(const std::vector<ShapeSpec>& shapes,
                                                                  const std::vector<std::vector<int>>& phases) const {
  const int n = samples_, J = joints_, G = groups_.group_count(), S = static_cast<int>(shapes.size());
  const int K = phases.empty() ? n : static_cast<int>(phases[0].size());
  std::vector<PhaseGroupTable> out(S, zero_table(pair_count(), K, G));
  const auto groups_of = groups_of_joints(groups_, J);
  parallel_for(pair_count(), threads_, [&](int p, int) {
    std::vector<float> d(static_cast<size_t>(n) + kernels::kLanes);
    Eigen::ArrayXf u(n);
    for (int q = 0; q < K; ++q) {
      const int phi = phases.empty() ? q : phases[p][q];
      for (int k = 0; k < J; ++k) {
        if (groups_of[k].empty()) continue;
        differences_at_phase(p, k, phi, d.data());
        for (int s = 0; s < S; ++s) {
          u = Eigen::Map<const Eigen::ArrayXf>(d.data(), n);
          shape_in_place(u, shapes[s]);
          const double mean = static_cast<double>(u.sum()) / n;
          double* row = out[s].values.data() + (static_cast<size_t>(p) * K + q) * G;
          for (int g : groups_of[k]) row[g] += mean;
        }
      }
    }
  });
  return out;
}

std::vector<PhaseGroupTable> DifferenceBank::tables(const std::vector<ShapeSpec>& shapes,
                                                    const std::vector<std::vector<int>>& phases) const {
  if (!stored()) return tables_from_features(shapes, phases);
  const int n = samples_, J = joints_, G = groups_.group_count(), S = static_cast<int>(shapes.size());
  const int K = phases.empty() ? n : static_cast<int>(phases[0].size());
  std::vector<PhaseGroupTable> out(S, zero_table(pair_count(), K, G));
  const auto groups_of = groups_of_joints(groups_, J);
  const size_t block = static_cast<size_t>(n) * n * J;
  parallel_for(pair_count(), threads_, [&](int p, int) {
    Eigen::ArrayXf u(n);
    for (int q = 0; q < K; ++q) {
      const int phi = phases.empty() ? q : phases[p][q];
      for (int k = 0; k < J; ++k) {
        if (groups_of[k].empty()) continue;
        // u = F(x / scale) over the stored samples of (φ, k).
        const size_t off = (static_cast<size_t>(phi) * J + k) * n;
        for (int s = 0; s < S; ++s) {
          u = Eigen::Map<const Eigen::ArrayXf>(x_.data() + block * p + off, n);
          shape_in_place(u, shapes[s]);
          double* row = out[s].values.data() + (static_cast<size_t>(p) * K + q) * G;
          for (int g : groups_of[k]) row[g] += static_cast<double>(u.sum()) / n;
        }
      }
    }
  });
  return out;
}

}  // namespace plm
