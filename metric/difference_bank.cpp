#include "metric/difference_bank.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "metric/components.h"
#include "metric/fast_pow.h"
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
                               Component component, const WeightGroups& groups, int threads)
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
    case Shaping::power:
      kernels::pow_positive(u.data(), u.data(), static_cast<int>(u.size()), static_cast<float>(sh.n));
      break;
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

// The tables of S shapes over K entries a pair: shaped_means(p, q, k, d, u, m)
// writes to m[s] the mean over samples of shape s of joint k's differences
// at entry q of pair p (d and u are scratch: N + kLanes floats, N floats);
// each mean is added into the groups the joint is in.
template <class ShapedMeans>
std::vector<PhaseGroupTable> group_tables(const DifferenceBank& bank, int K, int S, ShapedMeans&& shaped_means) {
  const int J = bank.joints(), G = bank.groups().group_count();
  std::vector<PhaseGroupTable> out(S, zero_table(bank.pair_count(), K, G));
  const auto groups_of = groups_of_joints(bank.groups(), J);
  parallel_for(bank.pair_count(), bank.threads(), [&](int p, int) {
    std::vector<float> d(static_cast<size_t>(bank.samples()) + kernels::kLanes);
    Eigen::ArrayXf u(bank.samples());
    std::vector<double> means(S);
    for (int q = 0; q < K; ++q)
      for (int k = 0; k < J; ++k) {
        if (groups_of[k].empty()) continue;
        shaped_means(p, q, k, d.data(), u, means.data());
        for (int s = 0; s < S; ++s) {
          double* row = out[s].values.data() + (static_cast<size_t>(p) * K + q) * G;
          for (int g : groups_of[k]) row[g] += means[s];
        }
      }
  });
  return out;
}

// m[s] = mean over the n samples of F_s(x), x the differences at d.
void shaped_means(const float* d, int n, const std::vector<ShapeSpec>& shapes, Eigen::ArrayXf& u, double* m) {
  for (size_t s = 0; s < shapes.size(); ++s) {
    u = Eigen::Map<const Eigen::ArrayXf>(d, n);
    shape_in_place(u, shapes[s]);
    m[s] = static_cast<double>(u.sum()) / n;
  }
}

}  // namespace

std::vector<PhaseGroupTable> DifferenceBank::tables(const std::vector<ShapeSpec>& shapes,
                                                    const std::vector<std::vector<int>>& phases) const {
  const int n = samples_;
  const int K = phases.empty() ? n : static_cast<int>(phases[0].size());
  return group_tables(*this, K, static_cast<int>(shapes.size()),
                      [&](int p, int q, int k, float* d, Eigen::ArrayXf& u, double* m) {
                        differences_at_phase(p, k, phases.empty() ? q : phases[p][q], d);
                        shaped_means(d, n, shapes, u, m);
                      });
}

void KeptDifferences::keep(const DifferenceBank& bank, const std::vector<std::vector<int>>& phases) {
  bank_ = &bank;
  phases_ = phases.empty() ? 0 : static_cast<int>(phases[0].size());
  const int n = bank.samples(), J = bank.joints();
  const size_t per_pair = static_cast<size_t>(phases_) * J * n;
  x_.resize(per_pair * bank.pair_count());
  parallel_for(bank.pair_count(), bank.threads(), [&](int p, int) {
    std::vector<float> d(static_cast<size_t>(n) + kernels::kLanes);
    for (int q = 0; q < phases_; ++q)
      for (int k = 0; k < J; ++k) {
        bank.differences_at_phase(p, k, phases[p][q], d.data());
        std::copy(d.begin(), d.begin() + n, x_.data() + per_pair * p + (static_cast<size_t>(q) * J + k) * n);
      }
  });
}

std::vector<PhaseGroupTable> KeptDifferences::tables(const std::vector<ShapeSpec>& shapes) const {
  const int n = bank_->samples(), J = bank_->joints();
  const size_t per_pair = static_cast<size_t>(phases_) * J * n;
  return group_tables(*bank_, phases_, static_cast<int>(shapes.size()),
                      [&](int p, int q, int k, float*, Eigen::ArrayXf& u, double* m) {
                        shaped_means(x_.data() + per_pair * p + (static_cast<size_t>(q) * J + k) * n, n, shapes, u, m);
                      });
}

}  // namespace plm
