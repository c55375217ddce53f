#include "metric/frame_metric.h"


#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "metric/components.h"
#include "metric/fast_pow_lanes.h"
#include "metric/float_kernels.h"
#include "metric/float_kernels_avx2.h"
#include "stimuli/parallel.h"


namespace plm {
namespace {

// Chunks of joints and the rotation-angle kernel: metric/float_kernels.h.
using kernels::Chunk;
using kernels::load;
using kernels::rotation_angles_squared;
constexpr int kLanes = kernels::kLanes;

// |a_k − b_k|² of one chunk of joints; rows of 3·stride floats (x, y, z).
inline Chunk offset_squared(const float* a, const float* b, int stride) {
  const Chunk dx = load(a) - load(b);
  const Chunk dy = load(a + stride) - load(b + stride);
  const Chunk dz = load(a + 2 * stride) - load(b + 2 * stride);
  return dx.square() + dy.square() + dz.square();
}

// (x²)^n of a chunk by the vectorised pow (fast_pow_lanes.h), in two 4-lane
// halves: exactly 0 for x² = 0, and about 3x Eigen's float pow.
inline Chunk pow_chunk(const Chunk& x2, float n) {
  static_assert(kLanes == 8, "a chunk is two 4-lane vectors");
  using kernels::lanes::Floats4;
  using kernels::lanes::Ints4;
  const Floats4 nv = kernels::lanes::splat<Floats4>(n);
  Floats4 half[2];
  std::memcpy(half, x2.data(), sizeof half);
  half[0] = kernels::lanes::pow_lanes<Floats4, Ints4>(half[0], nv);
  half[1] = kernels::lanes::pow_lanes<Floats4, Ints4>(half[1], nv);
  Chunk out;
  std::memcpy(out.data(), half, sizeof half);
  return out;
}

// F applied to x given as x² (every component: squared offsets, squared
// angles), with the weight's scale folded in: squared c·x², Manhattan c·x,
// sigmoid c·u/(1+u) with u = x·param (param = 1/s), power c·(x²)^param
// (param = n/2).
template <Shaping S>
inline Chunk shaped(const Chunk& x2, float param) {
  if constexpr (S == Shaping::squared) {
    return x2;
  } else if constexpr (S == Shaping::manhattan) {
    return x2.sqrt();
  } else if constexpr (S == Shaping::sigmoid) {
    const Chunk u = x2.sqrt() * param;
    return u / (1.0f + u);
  } else {
    return pow_chunk(x2, param);
  }
}

// Row kernel of one term: out[j] += Σ_k c_k F(x_k(a, b_j)) for `count` frames
// of b, `b` pointing at the first frame's rows, `b_step` floats between frames.
template <Component C, Shaping S>
struct RowKernel {
  template <class K>
  static void run(const K& k, const float* a, const float* b, size_t b_step, int count, float* out) {
    const int stride = k.stride;
    const float* w = k.weights.data();
    const int* chunks = k.chunks.data();
    const int nc = static_cast<int>(k.chunks.size());
    for (int j = 0; j < count; ++j, b += b_step) {
      Chunk acc = Chunk::Zero();
      for (int q = 0; q < nc; ++q) {
        const int c = chunks[q];
        if constexpr (C == Component::angles)
          acc += load(w + c) * shaped<S>(rotation_angles_squared(a + c, b + c, stride), k.param);
        else
          acc += load(w + c) * shaped<S>(offset_squared(a + c, b + c, stride), k.param);
      }
      out[j] += acc.sum();
    }
  }
};
}  // namespace

// The AVX2 row kernel of a term, or nullptr (no AVX2 build or CPU).
template <class K>
using RowOf = void (*)(const K&, const float* a, const float* b, size_t b_step, int count, float* out);

template <class K>
static RowOf<K> avx2_row_kernel([[maybe_unused]] Component c, [[maybe_unused]] Shaping s) {
#ifdef PLM_HAVE_AVX2_KERNELS
  if (!kernels::avx2_available()) return nullptr;
  const bool angles = c == Component::angles;
  switch (s) {
    case Shaping::squared: return angles ? &kernels::avx2_row<true, Shaping::squared, K> : &kernels::avx2_row<false, Shaping::squared, K>;
    case Shaping::manhattan: return angles ? &kernels::avx2_row<true, Shaping::manhattan, K> : &kernels::avx2_row<false, Shaping::manhattan, K>;
    case Shaping::sigmoid: return angles ? &kernels::avx2_row<true, Shaping::sigmoid, K> : &kernels::avx2_row<false, Shaping::sigmoid, K>;
    case Shaping::power: return angles ? &kernels::avx2_row<true, Shaping::power, K> : &kernels::avx2_row<false, Shaping::power, K>;
  }
#endif
  return nullptr;
}

Result<FrameMetric> FrameMetric::create(int joints, std::vector<FrameTerm> terms, FrameKernels choice) {
  if (joints < 0) return InputError{"", "", "a metric needs a joint count >= 0"};
  FrameMetric m;
  m.joints_ = joints;
  const int stride = (joints + kLanes - 1) / kLanes * kLanes;
  for (size_t t = 0; t < terms.size(); ++t) {
    const FrameTerm& term = terms[t];
    const std::string where = "term " + std::to_string(t);
    if (static_cast<int>(term.joint_weights.size()) != joints)
      return InputError{"", where,
                        "has " + std::to_string(term.joint_weights.size()) + " joint weights for " +
                            std::to_string(joints) + " joints"};
    for (double w : term.joint_weights)
      if (!std::isfinite(w) || w < 0) return InputError{"", where, "joint weights must be finite and >= 0"};
    if (!std::isfinite(term.scale) || term.scale <= 0) return InputError{"", where, "scale must be > 0"};
    if (term.shaping == Shaping::power && (!std::isfinite(term.n) || term.n <= 0))
      return InputError{"", where, "power n must be > 0"};
    Kernel k;
    k.component = term.component;
    k.stride = stride;
    k.weights.assign(stride, 0.0f);
    const double s = term.scale;
    double fold = 1.0;
    switch (term.shaping) {
      case Shaping::squared: fold = 1.0 / (s * s); break;
      case Shaping::manhattan: fold = 1.0 / s; break;
      case Shaping::sigmoid: fold = 1.0, k.param = static_cast<float>(1.0 / s); break;
      case Shaping::power:
        fold = std::pow(s, -term.n);
        k.param = static_cast<float>(term.n / 2.0);
        break;
    }
    for (int j = 0; j < joints; ++j) k.weights[j] = static_cast<float>(term.joint_weights[j] * fold);
    for (int c = 0; c < stride; c += kLanes)
      if (std::any_of(k.weights.begin() + c, k.weights.begin() + c + kLanes, [](float w) { return w != 0.0f; }))
        k.chunks.push_back(c);
    auto pick = [&](auto component) -> RowFn {
      constexpr Component C = decltype(component)::value;
      switch (term.shaping) {
        case Shaping::squared: return &RowKernel<C, Shaping::squared>::template run<Kernel>;
        case Shaping::manhattan: return &RowKernel<C, Shaping::manhattan>::template run<Kernel>;
        case Shaping::sigmoid: return &RowKernel<C, Shaping::sigmoid>::template run<Kernel>;
        case Shaping::power: return &RowKernel<C, Shaping::power>::template run<Kernel>;
      }
      return nullptr;
    };
    switch (term.component) {
      case Component::angles: k.row = pick(std::integral_constant<Component, Component::angles>{}); break;
      case Component::positions: k.row = pick(std::integral_constant<Component, Component::positions>{}); break;
      case Component::velocities: k.row = pick(std::integral_constant<Component, Component::velocities>{}); break;
    }
    if (choice == FrameKernels::automatic)
      if (RowFn fast = avx2_row_kernel<Kernel>(term.component, term.shaping)) k.row = fast, k.avx2 = true;
    m.kernels_.push_back(std::move(k));
  }
  for (int j = 0; j < joints; ++j)
    if (std::any_of(terms.begin(), terms.end(), [&](const FrameTerm& t) { return t.joint_weights[j] > 0; }))
      m.weighted_.push_back(j);
  const int compact_stride = (static_cast<int>(m.weighted_.size()) + kLanes - 1) / kLanes * kLanes;
  if (compact_stride < stride) {
    std::vector<FrameTerm> on_weighted = terms;
    for (FrameTerm& t : on_weighted) {
      std::vector<double> w;
      for (int j : m.weighted_) w.push_back(t.joint_weights[j]);
      t.joint_weights = std::move(w);
    }
    auto c = create(static_cast<int>(m.weighted_.size()), std::move(on_weighted), choice);
    if (!c) return c.error();
    m.compact_ = std::make_shared<const FrameMetric>(std::move(*c));
  }
  m.terms_ = std::move(terms);
  return m;
}

bool FrameMetric::uses_avx2() const {
  return std::any_of(kernels_.begin(), kernels_.end(), [](const Kernel& k) { return k.avx2; });
}

Result<FrameMetric> FrameMetric::from_metric(const Metric& metric, FrameKernels choice) {
  const int J = static_cast<int>(metric.joint_names().size());
  for (int g = 0; g < metric.groups.group_count(); ++g)
    for (int k : metric.groups.joints[g])
      if (k < 0 || k >= J)
        return InputError{"", "group " + metric.groups.names[g], "joint index " + std::to_string(k) + " outside the skeleton"};
  std::vector<FrameTerm> terms;
  for (const MetricTerm& t : metric.terms)
    terms.push_back({t.component, t.shaping, t.n, t.scale, joint_weights(t, metric.groups, J)});
  return create(J, std::move(terms), choice);
}

std::string FrameMetric::mismatch(const FrameFeatures& f) const {
  if (f.joints() == joints_) return "";
  return "metric is for " + std::to_string(joints_) + " joints, frames have " + std::to_string(f.joints());
}

void FrameMetric::accumulate(const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end, float* out) const {
  std::fill(out, out + (end - begin), 0.0f);
  if (begin >= end) return;
  const int s = b.stride();
  for (const Kernel& k : kernels_) {
    switch (k.component) {
      case Component::angles: k.row(k, a.rotations(i), b.rotations(begin), 4 * static_cast<size_t>(s), end - begin, out); break;
      case Component::positions: k.row(k, a.positions(i), b.positions(begin), 3 * static_cast<size_t>(s), end - begin, out); break;
      case Component::velocities: k.row(k, a.velocities(i), b.velocities(begin), 3 * static_cast<size_t>(s), end - begin, out); break;
    }
  }
}

void FrameMetric::term_values(int t, const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end,
                              float* out) const {
  std::fill(out, out + (end - begin), 0.0f);
  if (begin >= end) return;
  const Kernel& k = kernels_[t];
  const size_t s = b.stride();
  switch (k.component) {
    case Component::angles: k.row(k, a.rotations(i), b.rotations(begin), 4 * s, end - begin, out); break;
    case Component::positions: k.row(k, a.positions(i), b.positions(begin), 3 * s, end - begin, out); break;
    case Component::velocities: k.row(k, a.velocities(i), b.velocities(begin), 3 * s, end - begin, out); break;
  }
}

float FrameMetric::distance_given_term(const FrameFeatures& a, int i, const FrameFeatures& b, int j, int t,
                                       float value) const {
  // accumulate() for one frame, term t's row kernel replaced by its value
  // (the kernel adds its term to out[0] as this adds `value`).
  float d = 0.0f;
  const size_t s = b.stride();
  for (size_t k = 0; k < kernels_.size(); ++k) {
    const Kernel& kn = kernels_[k];
    if (static_cast<int>(k) == t) {
      d += value;
      continue;
    }
    switch (kn.component) {
      case Component::angles: kn.row(kn, a.rotations(i), b.rotations(j), 4 * s, 1, &d); break;
      case Component::positions: kn.row(kn, a.positions(i), b.positions(j), 3 * s, 1, &d); break;
      case Component::velocities: kn.row(kn, a.velocities(i), b.velocities(j), 3 * s, 1, &d); break;
    }
  }
  return d;
}

float FrameMetric::distance(const FrameFeatures& a, int i, const FrameFeatures& b, int j) const {
  float d = std::numeric_limits<float>::quiet_NaN();
  if (a.joints() != joints_ || b.joints() != joints_ || i < 0 || i >= a.frames() || j < 0 || j >= b.frames()) return d;
  accumulate(a, i, b, j, j + 1, &d);
  return d;
}

bool FrameMetric::distances(const FrameFeatures& a, int i, const FrameFeatures& b, int begin, int end, float* out) const {
  if (a.joints() != joints_ || b.joints() != joints_ || i < 0 || i >= a.frames() || begin < 0 || end > b.frames() ||
      begin > end)
    return false;
  accumulate(a, i, b, begin, end, out);
  return true;
}

Status FrameMetric::motion_map(const FrameFeatures& a, const FrameFeatures& b, std::span<float> out, int threads) const {
  for (const FrameFeatures* f : {&a, &b})
    if (std::string e = mismatch(*f); !e.empty()) return InputError{"", "", e};
  const size_t n = a.frames(), m = b.frames();
  if (out.size() != n * m)
    return InputError{"", "", "motion map buffer holds " + std::to_string(out.size()) + " floats, needs " + std::to_string(n * m)};
  if (compact_) {
    // Only the weighted joints: fewer chunks per pair.
    const FrameFeatures ca = a.joint_subset(weighted_), cb = b.joint_subset(weighted_);
    compact_->map_tiles(ca, cb, out.data(), threads);
  } else {
    map_tiles(a, b, out.data(), threads);
  }
  return Ok{};
}

void FrameMetric::map_tiles(const FrameFeatures& a, const FrameFeatures& b, float* out, int threads) const {
  // Tiles: kRows frames of a against kCols frames of b, so that the b tile
  // (about 240 KB for all three components of 21 joints) stays in cache
  // while the rows of a pass over it. One tile row per work item.
  constexpr int kRows = 16, kCols = 256;
  const int n = a.frames(), m = b.frames();
  const int row_tiles = (n + kRows - 1) / kRows;
  parallel_for(row_tiles, std::max(1, threads), [&](int t, int) {
    const int i0 = t * kRows, i1 = std::min(n, i0 + kRows);
    for (int j0 = 0; j0 < m; j0 += kCols) {
      const int j1 = std::min(m, j0 + kCols);
      for (int i = i0; i < i1; ++i) accumulate(a, i, b, j0, j1, out + static_cast<size_t>(i) * m + j0);
    }
  });
}

Result<std::vector<float>> FrameMetric::motion_map(const FrameFeatures& a, const FrameFeatures& b, int threads) const {
  std::vector<float> out(static_cast<size_t>(a.frames()) * b.frames());
  if (Status s = motion_map(a, b, std::span<float>(out), threads); !s) return s.error();
  return out;
}

Result<ClipMatch> FrameMetric::clip_distance(const FrameFeatures& a, const FrameFeatures& b) const {
  const int n = a.frames();
  if (n == 0) return InputError{"", "", "clip has no samples"};
  if (b.frames() != n)
    return InputError{"", "", "clips have " + std::to_string(n) + " and " + std::to_string(b.frames()) +
                                  " samples; resample both to the same N"};
  auto map = motion_map(a, b, 1);
  if (!map) return map.error();
  ClipMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int phi = 0; phi < n; ++phi) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += (*map)[static_cast<size_t>(i) * n + (i + phi) % n];
    if (s / n < best.distance) best.distance = s / n, best.phase = phi;
  }
  return best;
}

}  // namespace plm
