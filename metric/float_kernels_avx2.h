#pragma once
// The runtime metric's row kernels (frame_metric.cpp) in AVX2 with FMA: one
// 256-bit register per chunk of kLanes = 8 joints instead of two SSE2
// registers, and fused multiply-adds. Picked at run time when the CPU has
// both (avx2_available()); the SSE2 kernels in frame_metric.cpp stay the
// portable path. Internal; included by frame_metric.cpp only.
//
// Only compiler intrinsics are used inside the target("avx2,fma") functions
// (always inlined, no out-of-line copies): nothing compiled for AVX2 can be
// merged by the linker into code that runs on a CPU without it. Power
// shaping's uⁿ is fast_pow_lanes.h's, 8 lanes wide here.
#include <cstddef>

#include "metric/fast_pow_lanes.h"
#include "metric/frame_features.h"
#include "metric/metric.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PLM_HAVE_AVX2_KERNELS 1
#include <immintrin.h>
#endif

namespace plm::kernels {

#ifdef PLM_HAVE_AVX2_KERNELS
static_assert(FrameFeatures::kLanes == 8, "one AVX register holds one chunk of joints");

inline bool avx2_available() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

#define PLM_AVX2 __attribute__((target("avx2,fma")))

// |a_k − b_k|² of one chunk; rows of 3·stride floats (x, y, z).
PLM_AVX2 inline __m256 avx2_offset_squared(const float* a, const float* b, int stride) {
  const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(a), _mm256_loadu_ps(b));
  const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(a + stride), _mm256_loadu_ps(b + stride));
  const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(a + 2 * stride), _mm256_loadu_ps(b + 2 * stride));
  return _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
}

PLM_AVX2 inline __m256 avx2_square_sum4(__m256 p, __m256 q, __m256 r, __m256 s) {
  return _mm256_add_ps(_mm256_fmadd_ps(q, q, _mm256_mul_ps(p, p)), _mm256_fmadd_ps(s, s, _mm256_mul_ps(r, r)));
}

// θ² of a_k⁻¹ b_k, as rotation_angles_squared in float_kernels.h (same
// u = tan²(θ/4) and the same polynomial, evaluated with FMAs).
PLM_AVX2 inline __m256 avx2_rotation_angles_squared(const float* a, const float* b, int stride) {
  __m256 av[4], bv[4];
  for (int r = 0; r < 4; ++r) av[r] = _mm256_loadu_ps(a + r * stride), bv[r] = _mm256_loadu_ps(b + r * stride);
  const __m256 dm = avx2_square_sum4(_mm256_sub_ps(av[0], bv[0]), _mm256_sub_ps(av[1], bv[1]),
                                     _mm256_sub_ps(av[2], bv[2]), _mm256_sub_ps(av[3], bv[3]));
  const __m256 dp = avx2_square_sum4(_mm256_add_ps(av[0], bv[0]), _mm256_add_ps(av[1], bv[1]),
                                     _mm256_add_ps(av[2], bv[2]), _mm256_add_ps(av[3], bv[3]));
  // The floor only keeps a zero quaternion finite (u = 0).
  const __m256 u = _mm256_div_ps(_mm256_min_ps(dm, dp), _mm256_max_ps(_mm256_max_ps(dm, dp), _mm256_set1_ps(1e-30f)));
  const __m256 u2 = _mm256_mul_ps(u, u), u4 = _mm256_mul_ps(u2, u2);
  const __m256 p01 = _mm256_fmadd_ps(u, _mm256_set1_ps(-3.3331990740e-01f), _mm256_set1_ps(9.9999990099e-01f));
  const __m256 p23 = _mm256_fmadd_ps(u, _mm256_set1_ps(-1.4019480301e-01f), _mm256_set1_ps(1.9969723797e-01f));
  const __m256 p45 = _mm256_fmadd_ps(u, _mm256_set1_ps(-5.9486367223e-02f), _mm256_set1_ps(9.9142910744e-02f));
  const __m256 p67 = _mm256_fmadd_ps(u, _mm256_set1_ps(-4.6932705784e-03f), _mm256_set1_ps(2.4252384146e-02f));
  const __m256 r = _mm256_fmadd_ps(u4, _mm256_fmadd_ps(u2, p67, p45), _mm256_fmadd_ps(u2, p23, p01));
  return _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(16.0f), u), _mm256_mul_ps(r, r));
}

// F(x) from x², the scale folded into the weights (as shaped<S> in frame_metric.cpp).
template <Shaping S>
PLM_AVX2 inline __m256 avx2_shaped(__m256 x2, __m256 param) {
  if constexpr (S == Shaping::squared) {
    return x2;
  } else if constexpr (S == Shaping::manhattan) {
    return _mm256_sqrt_ps(x2);
  } else if constexpr (S == Shaping::sigmoid) {
    const __m256 u = _mm256_mul_ps(_mm256_sqrt_ps(x2), param);
    return _mm256_div_ps(u, _mm256_add_ps(_mm256_set1_ps(1.0f), u));
  } else {
    // param = n/2 in every lane: (x²)^(n/2) = xⁿ.
    alignas(32) float v[8];
    _mm256_store_ps(v, x2);
    lanes::pow8_in_place(v, _mm_cvtss_f32(_mm256_castps256_ps128(param)));
    return _mm256_load_ps(v);
  }
}

PLM_AVX2 inline float avx2_sum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// out[j] += Σ_k c_k F(x_k(a, b_j)) for `count` frames of b: the row kernel of
// one term (K is FrameMetric's kernel: stride, weights, chunks, param).
template <bool Angles, Shaping S, class K>
PLM_AVX2 void avx2_row(const K& k, const float* a, const float* b, size_t b_step, int count, float* out) {
  const int stride = k.stride;
  const float* w = k.weights.data();
  const int* chunks = k.chunks.data();
  const int nc = static_cast<int>(k.chunks.size());
  const __m256 param = _mm256_set1_ps(k.param);
  for (int j = 0; j < count; ++j, b += b_step) {
    __m256 acc = _mm256_setzero_ps();
    for (int q = 0; q < nc; ++q) {
      const int c = chunks[q];
      const __m256 x2 = Angles ? avx2_rotation_angles_squared(a + c, b + c, stride)
                               : avx2_offset_squared(a + c, b + c, stride);
      acc = _mm256_fmadd_ps(_mm256_loadu_ps(w + c), avx2_shaped<S>(x2, param), acc);
    }
    out[j] += avx2_sum(acc);
  }
}

#undef PLM_AVX2
#else
inline bool avx2_available() { return false; }
#endif

}  // namespace plm::kernels
