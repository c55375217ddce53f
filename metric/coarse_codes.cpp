#include "metric/coarse_codes.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "metric/float_kernels_avx2.h"

namespace plm::coarse {

int row_bytes(int dims) { return (dims + 31) / 32 * 32; }

double step_for(const std::vector<double>& low, const std::vector<double>& high) {
  double widest = 0;
  for (size_t d = 0; d < low.size(); ++d) widest = std::max(widest, high[d] - low[d]);
  return widest > 0 && std::isfinite(widest) ? widest / kLevels : 1.0;
}

double encode(const std::vector<double>& low, double step, const double* e, uint8_t* row) {
  const int dims = static_cast<int>(low.size());
  std::memset(row, 0, row_bytes(dims));
  double r2 = 0;
  for (int d = 0; d < dims; ++d) {
    // Clamped: a query outside the database's range still gets a valid
    // code, its distance to the grid point counted in r.
    const double c = std::clamp(std::round((e[d] - low[d]) / step), 0.0, static_cast<double>(kLevels));
    row[d] = static_cast<uint8_t>(c);
    const double off = e[d] - (low[d] + step * c);
    r2 += off * off;
  }
  return std::sqrt(r2);
}

int32_t squared_norm(const uint8_t* row, int stride) {
  int32_t s = 0;
  for (int d = 0; d < stride; ++d) s += static_cast<int32_t>(row[d]) * row[d];
  return s;
}

void squared_distances_portable(CodeRows rows, int count, const int* idx, const uint8_t* q, int32_t q_norm,
                                int32_t* out) {
  for (int i = 0; i < count; ++i) {
    const int r = idx ? idx[i] : i;
    const uint8_t* c = rows.first + static_cast<size_t>(r) * rows.stride;
    int32_t dot = 0;
    for (int d = 0; d < rows.stride; ++d) dot += static_cast<int32_t>(c[d]) * q[d];
    out[i] = rows.norms[r] + q_norm - 2 * dot;
  }
}

#ifdef PLM_HAVE_AVX2_KERNELS
namespace {

#define PLM_CODES_AVX2 __attribute__((target("avx2")))

// c·q over K chunks of 32 codes (the query's chunks in registers): the byte
// multiply-add sums two 7-bit products into 16 bits (at most 2·127² =
// 32258, no saturation), the word multiply-add by ones widens pairs of those
// into 32-bit lanes.
template <int K>
PLM_CODES_AVX2 inline __m256i avx2_dot_lanes(const uint8_t* c, const __m256i* qv) {
  const __m256i ones = _mm256_set1_epi16(1);
  __m256i acc = _mm256_madd_epi16(_mm256_maddubs_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c)), qv[0]), ones);
  for (int o = 1; o < K; ++o)
    acc = _mm256_add_epi32(
        acc, _mm256_madd_epi16(
                 _mm256_maddubs_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + 32 * o)), qv[o]), ones));
  return acc;
}

// Rows of K chunks, four at a time: their lanes summed by one horizontal-add
// tree instead of one reduction per row.
template <int K>
PLM_CODES_AVX2 void squared_distances_avx2(CodeRows rows, int count, const int* idx, const uint8_t* q, int32_t q_norm,
                                           int32_t* out) {
  __m256i qv[K];
  for (int o = 0; o < K; ++o) qv[o] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 32 * o));
  const size_t stride = rows.stride;
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    int r[4];
    for (int j = 0; j < 4; ++j) r[j] = idx ? idx[i + j] : i + j;
    const __m256i a0 = avx2_dot_lanes<K>(rows.first + r[0] * stride, qv);
    const __m256i a1 = avx2_dot_lanes<K>(rows.first + r[1] * stride, qv);
    const __m256i a2 = avx2_dot_lanes<K>(rows.first + r[2] * stride, qv);
    const __m256i a3 = avx2_dot_lanes<K>(rows.first + r[3] * stride, qv);
    const __m256i t = _mm256_hadd_epi32(_mm256_hadd_epi32(a0, a1), _mm256_hadd_epi32(a2, a3));
    const __m128i dots = _mm_add_epi32(_mm256_castsi256_si128(t), _mm256_extracti128_si256(t, 1));
    const __m128i norms = _mm_setr_epi32(rows.norms[r[0]], rows.norms[r[1]], rows.norms[r[2]], rows.norms[r[3]]);
    const __m128i d = _mm_sub_epi32(_mm_add_epi32(norms, _mm_set1_epi32(q_norm)), _mm_add_epi32(dots, dots));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), d);
  }
  for (; i < count; ++i) {
    const int r = idx ? idx[i] : i;
    const __m256i a = avx2_dot_lanes<K>(rows.first + r * stride, qv);
    __m128i s = _mm_add_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
    out[i] = rows.norms[r] + q_norm - 2 * _mm_cvtsi128_si32(s);
  }
}

#undef PLM_CODES_AVX2

using RowsFn = void (*)(CodeRows, int, const int*, const uint8_t*, int32_t, int32_t*);

// The kernel for rows of `chunks` chunks of 32 codes (up to 8: 256
// coordinates, 25 joints' rotations); nullptr past that.
RowsFn avx2_kernel(int chunks) {
  static constexpr RowsFn kByChunks[] = {nullptr,
                                         &squared_distances_avx2<1>,
                                         &squared_distances_avx2<2>,
                                         &squared_distances_avx2<3>,
                                         &squared_distances_avx2<4>,
                                         &squared_distances_avx2<5>,
                                         &squared_distances_avx2<6>,
                                         &squared_distances_avx2<7>,
                                         &squared_distances_avx2<8>};
  return chunks >= 1 && chunks <= 8 ? kByChunks[chunks] : nullptr;
}

}  // namespace
#endif

void squared_distances(CodeRows rows, int count, const int* idx, const uint8_t* q, int32_t q_norm, int32_t* out) {
#ifdef PLM_HAVE_AVX2_KERNELS
  if (kernels::avx2_available())
    if (auto fast = avx2_kernel(rows.stride / 32)) return fast(rows, count, idx, q, q_norm, out);
#endif
  squared_distances_portable(rows, count, idx, q, q_norm, out);
}

}  // namespace plm::coarse
