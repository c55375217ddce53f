#include "metric/fast_pow.h"


#include <algorithm>
#include <cstdint>
#include <cstring>

#include "metric/fast_pow_lanes.h"

namespace plm::kernels {

namespace {

// The lanes (fast_pow_lanes.h) in 4-lane portable loops, and in 8-lane
// loops built for AVX2 and picked at run time. AVX2 without FMA: the same IEEE
// operations on both paths, so the values do not depend on the CPU.
using lanes::Floats4;
using lanes::Floats8;
using lanes::Ints4;
using lanes::Ints8;
using lanes::pow_lanes;
using lanes::splat;

#define PLM_INLINE __attribute__((always_inline)) inline

template <class F, class I>
PLM_INLINE void pow_loop(const float* u, float* out, int count, float n) {
  constexpr int width = sizeof(F) / sizeof(float);
  const F nv = splat<F>(n);
  int i = 0;
  for (; i + width <= count; i += width) {
    F v;
    std::memcpy(&v, u + i, sizeof v);
    v = pow_lanes<F, I>(v, nv);
    std::memcpy(out + i, &v, sizeof v);
  }
  if (i == count) return;
  // The tail through lanes padded with ones.
  float rest[width];
  std::fill(rest, rest + width, 1.0f);
  std::copy(u + i, u + count, rest);
  F v;
  std::memcpy(&v, rest, sizeof v);
  v = pow_lanes<F, I>(v, nv);
  std::memcpy(rest, &v, sizeof v);
  std::copy(rest, rest + (count - i), out + i);
}

void pow_portable(const float* u, float* out, int count, float n) { pow_loop<Floats4, Ints4>(u, out, count, n); }

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
__attribute__((target("avx2"))) void pow_avx2(const float* u, float* out, int count, float n) {
  pow_loop<Floats8, Ints8>(u, out, count, n);
}

using PowFn = void (*)(const float*, float*, int, float);
PowFn pick() { return __builtin_cpu_supports("avx2") ? &pow_avx2 : &pow_portable; }
#else
using PowFn = void (*)(const float*, float*, int, float);
PowFn pick() { return &pow_portable; }
#endif

}  // namespace

void pow_positive(const float* u, float* out, int count, float n) {
  static const PowFn fn = pick();
  fn(u, out, count, n);
}

void pow_positive_portable(const float* u, float* out, int count, float n) { pow_portable(u, out, count, n); }

}  // namespace plm::kernels

#undef PLM_INLINE
