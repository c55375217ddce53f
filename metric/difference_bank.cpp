#include "metric/difference_bank.h"

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "metric/components.h"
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
  if (!store) {
    if (component_ == Component::angles) return;
    points_.resize(walkers_.size());
    const int n = samples_;
    for (size_t w = 0; w < walkers_.size(); ++w) {
      const auto& pts = component_ == Component::positions ? walkers_[w].positions : walkers_[w].velocities;
      std::vector<float>& out = points_[w];
      out.resize(static_cast<size_t>(joints_) * 3 * 2 * n);
      for (int k = 0; k < joints_; ++k)
        for (int c = 0; c < 3; ++c)
          for (int i = 0; i < 2 * n; ++i)
            out[(static_cast<size_t>(k) * 3 + c) * 2 * n + i] = static_cast<float>(pts[i % n][k][c]);
    }
    return;
  }
  const size_t block = static_cast<size_t>(samples_) * samples_ * joints_;
  x_.resize(block * pairs_.size());
  parallel_for(pair_count(), threads_, [&](int p, int) {
    std::vector<double> x;
    raw_block(p, x);
    float* dst = x_.data() + block * p;
    for (size_t e = 0; e < block; ++e) dst[e] = static_cast<float>(x[e]);
  });
}

void DifferenceBank::raw_block(int pair, std::vector<double>& x) const {
  const int n = samples_, J = joints_;
  x.assign(static_cast<size_t>(n) * n * J, 0.0);
  const WalkerFeatures& a = walkers_[pairs_[pair].first];
  const WalkerFeatures& b = walkers_[pairs_[pair].second];
  std::vector<double> d(J);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      joint_differences(component_, a, i, b, j, d.data());
      // Sample j of b is matched to sample i of a at phase φ = j − i (mod N).
      const int phi = ((j - i) % n + n) % n;
      for (int k = 0; k < J; ++k) x[(static_cast<size_t>(phi) * J + k) * n + i] = d[k];
    }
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

std::vector<PhaseGroupTable> DifferenceBank::tables_from_points(const std::vector<ShapeSpec>& shapes,
                                                                const std::vector<std::vector<int>>& phases) const {
  const int n = samples_, J = joints_, G = groups_.group_count(), S = static_cast<int>(shapes.size());
  const int K = phases.empty() ? n : static_cast<int>(phases[0].size());
  std::vector<PhaseGroupTable> out(S, zero_table(pair_count(), K, G));
  const auto groups_of = groups_of_joints(groups_, J);
  const size_t axis = 2 * static_cast<size_t>(n);
  using Map = Eigen::Map<const Eigen::ArrayXf>;
  parallel_for(pair_count(), threads_, [&](int p, int) {
    const float* A = points_[pairs_[p].first].data();
    const float* B = points_[pairs_[p].second].data();
    Eigen::ArrayXf d(n), u(n);
    for (int q = 0; q < K; ++q) {
      const int phi = phases.empty() ? q : phases[p][q];
      for (int k = 0; k < J; ++k) {
        if (groups_of[k].empty()) continue;
        // |a_k(i) − b_k(i + φ)| for all samples i at once.
        const float* a = A + 3 * k * axis;
        const float* b = B + 3 * k * axis + phi;
        d = ((Map(a, n) - Map(b, n)).square() + (Map(a + axis, n) - Map(b + axis, n)).square() +
             (Map(a + 2 * axis, n) - Map(b + 2 * axis, n)).square())
                .sqrt();
        for (int s = 0; s < S; ++s) {
          u = d;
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
  if (!points_.empty()) return tables_from_points(shapes, phases);
  const int n = samples_, J = joints_, G = groups_.group_count(), S = static_cast<int>(shapes.size());
  const int K = phases.empty() ? n : static_cast<int>(phases[0].size());
  std::vector<PhaseGroupTable> out(S, zero_table(pair_count(), K, G));
  const auto groups_of = groups_of_joints(groups_, J);
  const size_t block = static_cast<size_t>(n) * n * J;
  parallel_for(pair_count(), threads_, [&](int p, int) {
    std::vector<double> raw;
    Eigen::ArrayXf u(n);
    if (!stored()) raw_block(p, raw);
    for (int q = 0; q < K; ++q) {
      const int phi = phases.empty() ? q : phases[p][q];
      for (int k = 0; k < J; ++k) {
        if (groups_of[k].empty()) continue;
        const size_t off = (static_cast<size_t>(phi) * J + k) * n;
        for (int s = 0; s < S; ++s) {
          const ShapeSpec& sh = shapes[s];
          double sum = 0.0;
          if (stored()) {
            // Vectorised float path: u = F(x / scale).
            Eigen::Map<const Eigen::ArrayXf> x(x_.data() + block * p + off, n);
            u = x;
            shape_in_place(u, sh);
            sum = u.sum();
          } else {
            for (int i = 0; i < n; ++i) sum += shape(sh.shaping, raw[off + i], sh.n, sh.scale);
          }
          double* row = out[s].values.data() + (static_cast<size_t>(p) * K + q) * G;
          for (int g : groups_of[k]) row[g] += sum / n;
        }
      }
    }
  });
  return out;
}

}  // namespace plm
