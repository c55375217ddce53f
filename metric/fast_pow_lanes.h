#pragma once
// The lanes of the vectorised uⁿ (fast_pow.h), as inline templates on the
// compilers' generic vectors, for kernels that raise a register at a time:
// fast_pow.cpp's array loops and the runtime metric's power-shaped row
// kernels (frame_metric.cpp, float_kernels_avx2.h). Internal; not installed.
#include <cstdint>
#include <cstring>

// The 8-lane instantiations hold AVX vectors in functions without the AVX
// target; every one is inlined into code built for AVX2, so no such vector
// ever crosses a call. GCC reports this at the end of the file that
// instantiates them, so the note is silenced for the rest of it (internal
// header, included by the metric's kernel files only).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace plm::kernels::lanes {

// Written once on the compilers' generic vectors (GCC and Clang lower them
// to the machine's SIMD): 4 lanes for portable code (SSE2 on x86-64, NEON on
// ARM), 8 inside functions built for AVX2.
using Floats4 = float __attribute__((vector_size(16)));
using Ints4 = int32_t __attribute__((vector_size(16)));
using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = int32_t __attribute__((vector_size(32)));

#define PLM_INLINE __attribute__((always_inline)) inline

// A constant in every lane (folded at compile time).
template <class V, class T>
PLM_INLINE V splat(T c) {
  return V{} + c;
}

template <class F, class I>
PLM_INLINE F select(const I& mask, const F& yes, const F& no) {
  return reinterpret_cast<F>((reinterpret_cast<I>(yes) & mask) | (reinterpret_cast<I>(no) & ~mask));
}

// ln u for normal floats u > 0. u = 2^e·m with m in [√½, √2), so that
// t = (m − 1)/(m + 1) is within ±0.172 and ln m = 2 atanh t = 2(t + t³/3 +
// t⁵/5 + …): the series to t⁹ leaves 2e-9. ln 2 is used in two parts: e
// times the first (9 bits) is exact.
template <class F, class I>
PLM_INLINE F log_normal(const F& u) {
  const I bits = reinterpret_cast<I>(u);
  const F m1 = reinterpret_cast<F>((bits & splat<I>(0x007fffff)) | splat<I>(0x3f800000));  // in [1, 2)
  const I high = m1 > splat<F>(1.41421356f);
  const F m = select(high, m1 * splat<F>(0.5f), m1);
  // high is −1 where m was halved: e = field − 127 + 1 there.
  const F e = __builtin_convertvector(((bits >> 23) & splat<I>(0xff)) - splat<I>(127) - high, F);
  const F one = splat<F>(1.0f);
  const F t = (m - one) / (m + one), t2 = t * t, t4 = t2 * t2;
  // 1 + t²/3 + t⁴/5 + t⁶/7 + t⁸/9 by Estrin's scheme (a short dependency chain).
  const F series = (one + t2 * splat<F>(1.0f / 3)) +
                   t4 * ((splat<F>(1.0f / 5) + t2 * splat<F>(1.0f / 7)) + t4 * splat<F>(1.0f / 9));
  return e * splat<F>(0.693359375f) + (e * splat<F>(-2.12194440e-4f) + (t + t) * series);
}

// e^y for y in [−87, 88]: y = k ln 2 + r with |r| ≤ ln2 / 2, e^r by Taylor to
// r⁷ (error below 6e-9), 2^k put straight into the exponent field. k is
// rounded to nearest by the 1.5·2²³ trick (exact for |x| < 2²²).
template <class F, class I>
PLM_INLINE F exp_bounded(const F& y) {
  const F magic = splat<F>(12582912.0f);
  const F kf = (y * splat<F>(1.44269504f) + magic) - magic;
  const F r = (y - kf * splat<F>(0.693359375f)) - kf * splat<F>(-2.12194440e-4f), r2 = r * r, r4 = r2 * r2;
  const F p = ((splat<F>(1.0f) + r) + r2 * (splat<F>(0.5f) + r * splat<F>(1.0f / 6))) +
              r4 * ((splat<F>(1.0f / 24) + r * splat<F>(1.0f / 120)) +
                    r2 * (splat<F>(1.0f / 720) + r * splat<F>(1.0f / 5040)));
  const I two_k = (__builtin_convertvector(kf, I) + splat<I>(127)) << 23;
  return p * reinterpret_cast<F>(two_k);
}

// Selects rather than branches: zero (and below the normal range) gives 0,
// and so does n ln u < −87 (where 2^k would leave the normal range).
template <class F, class I>
PLM_INLINE F pow_lanes(const F& u, const F& n) {
  const F low = splat<F>(-87.0f), high = splat<F>(88.0f);
  const I zero = u < splat<F>(1.17549435e-38f);
  const F y = n * log_normal<F, I>(select(zero, splat<F>(1.0f), u));
  const I under = y < low;
  const F clamped = select(under, low, select(y > high, high, y));
  return select(zero | under, splat<F>(0.0f), exp_bounded<F, I>(clamped));
}

// v[0..7] = v[0..7]ⁿ in place. Through memory rather than a vector argument:
// a caller built for AVX2 inlines it without passing an 8-float vector to a
// function of another target (which Clang refuses).
PLM_INLINE void pow8_in_place(float* v, float n) {
  Floats8 x;
  std::memcpy(&x, v, sizeof x);
  x = pow_lanes<Floats8, Ints8>(x, splat<Floats8>(n));
  std::memcpy(v, &x, sizeof x);
}

#undef PLM_INLINE

}  // namespace plm::kernels::lanes
