#pragma once
// Float SIMD building blocks shared by the runtime metric (frame_metric.cpp)
// and the fit's precomputation (difference_bank.cpp): chunks of kLanes floats
// in fixed-size Eigen arrays, and the rotation angle between unit quaternions
// computed without atan2 or a branch. Internal; not installed.
//
// Eigen evaluates fixed-size arrays with SSE2 packets, sqrt (rsqrt and a
// Newton step) and pow included, which plain loops do not get without
// -fno-math-errno. Eigen 3.4 does not vectorise select(), so the kernels are
// branch-free arithmetic.
#include <Eigen/Core>

#include "metric/frame_features.h"

namespace plm::kernels {

constexpr int kLanes = FrameFeatures::kLanes;
template <class T>
using ChunkOf = Eigen::Array<T, kLanes, 1>;
using Chunk = ChunkOf<float>;

template <class T>
inline ChunkOf<T> load(const T* p) {
  return Eigen::Map<const ChunkOf<T>>(p);
}

// atan(√u)/√u for u in [0, 1]: a degree-7 polynomial in u fitted for
// relative error (1.0e-7 in exact arithmetic, 1.9e-7 evaluated in float),
// evaluated by Estrin's scheme (a short dependency chain: the kernel is
// bound by latency more than by arithmetic).
template <class T>
inline ChunkOf<T> atan_ratio(const ChunkOf<T>& u) {
  using C = ChunkOf<T>;
  const C u2 = u.square(), u4 = u2.square();
  const C p01 = T(9.9999990099e-01) + u * T(-3.3331990740e-01);
  const C p23 = T(1.9969723797e-01) + u * T(-1.4019480301e-01);
  const C p45 = T(9.9142910744e-02) + u * T(-5.9486367223e-02);
  const C p67 = T(2.4252384146e-02) + u * T(-4.6932705784e-03);
  return (p01 + u2 * p23) + u4 * (p45 + u2 * p67);
}

// θ_k² for θ_k the rotation angle of a_k⁻¹ b_k in [0, π] (angle_between), for
// kLanes consecutive entries (joints, or samples of one joint); rows of
// 4·stride floats (w, x, y, z), unit quaternions. With d∓ = |a ∓ b|², min(d−, d+) = 4 sin²(θ/4) and max(d−, d+) = 4 cos²(θ/4) (the smaller one is
// the shorter way round, as |w| is in angle_between), so u = min / max =
// tan²(θ/4) in [0, 1] and θ² = 16·u·(atan(√u)/√u)². The differences of nearly
// equal quaternions are exact in float, so this is exact near θ = 0 as
// angle_between's atan2 is, with no square root and no branch. T = float for
// the runtime; double where angles of a few µrad must keep their digits (the
// fit's precomputation: quaternions rounded to float are 3e-8 apart).
template <class T>
inline ChunkOf<T> rotation_angles_squared(const T* a, const T* b, int stride) {
  using C = ChunkOf<T>;
  const C aw = load(a), ax = load(a + stride), ay = load(a + 2 * stride), az = load(a + 3 * stride);
  const C bw = load(b), bx = load(b + stride), by = load(b + 2 * stride), bz = load(b + 3 * stride);
  const C dm = ((aw - bw).square() + (ax - bx).square()) + ((ay - by).square() + (az - bz).square());
  const C dp = ((aw + bw).square() + (ax + bx).square()) + ((ay + by).square() + (az + bz).square());
  // The floor only keeps a zero quaternion finite (u = 0).
  const C u = dm.min(dp) / dm.max(dp).max(T(1e-30));
  return T(16) * u * atan_ratio<T>(u).square();
}

}  // namespace plm::kernels
