// Coarse codes (metric/coarse_codes.h): the lower bound δ·|c − c'| − r − r'
// never exceeds the true distance and is within 2(r + r') of it, for points
// inside and outside the grid's range; the AVX2 kernel equals the portable
// one and a plain Σ(q − c)² for every row length, contiguous and indexed;
// and a negative control: without the residuals the bound overshoots.
#include "metric/coarse_codes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stimuli/random.h"

namespace {

namespace coarse = plm::coarse;

struct Grid {
  std::vector<double> low;
  double step = 1;
};

// Coordinates in [lo_d, hi_d] with ranges that differ by a factor of 20.
std::vector<double> point(plm::Random& rng, int dims, double outside = 0) {
  std::vector<double> e(dims);
  for (int d = 0; d < dims; ++d) e[d] = (0.1 + d % 20) * rng.uniform(-outside, 1 + outside) - 3;
  return e;
}

Grid grid(int dims) {
  std::vector<double> low(dims), high(dims);
  for (int d = 0; d < dims; ++d) low[d] = -3, high[d] = (0.1 + d % 20) - 3;
  return {low, coarse::step_for(low, high)};
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t d = 0; d < a.size(); ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return std::sqrt(s);
}

int32_t plain_squares(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  int32_t s = 0;
  for (size_t d = 0; d < a.size(); ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return s;
}

TEST(CoarseCodes, BoundNeverExceedsTheDistanceAndIsCloseToIt) {
  plm::Random rng(5);
  for (int dims : {1, 3, 63, 126, 210}) {
    const Grid g = grid(dims);
    const int bytes = coarse::row_bytes(dims);
    ASSERT_EQ(bytes % 32, 0);
    for (int trial = 0; trial < 300; ++trial) {
      // The second point sometimes outside the range (a query): its codes
      // clamp and its residual grows, and the bound still holds.
      const auto a = point(rng, dims), b = point(rng, dims, trial % 3 == 0 ? 0.5 : 0.0);
      std::vector<uint8_t> ca(bytes), cb(bytes);
      const double ra = coarse::encode(g.low, g.step, a.data(), ca.data());
      const double rb = coarse::encode(g.low, g.step, b.data(), cb.data());
      for (int d = dims; d < bytes; ++d) ASSERT_EQ(ca[d], 0) << "padding";
      for (uint8_t c : ca) ASSERT_LE(c, coarse::kLevels);
      EXPECT_LE(ra, g.step * std::sqrt(dims) / 2 * (1 + 1e-12)) << "a point in range is within half a step";
      const double bound = g.step * std::sqrt(plain_squares(ca, cb)) - ra - rb;
      const double truth = distance(a, b);
      EXPECT_LE(bound, truth * (1 + 1e-12)) << dims << " coordinates, trial " << trial;
      EXPECT_GE(bound, truth - 2 * (ra + rb) - 1e-12) << dims << " coordinates, trial " << trial;
    }
  }
}

TEST(CoarseCodes, WithoutTheResidualsTheBoundOvershoots) {
  // Negative control: the residuals are what make it a bound. Nearby points
  // on either side of a grid line are further apart in codes than in space.
  plm::Random rng(6);
  const int dims = 63;
  const Grid g = grid(dims);
  std::vector<uint8_t> ca(coarse::row_bytes(dims)), cb(ca.size());
  int overshoots = 0;
  for (int trial = 0; trial < 200; ++trial) {
    auto a = point(rng, dims), b = a;
    for (double& x : b) x += g.step * 0.6 * (rng.below(2) ? 1 : -1);
    coarse::encode(g.low, g.step, a.data(), ca.data());
    coarse::encode(g.low, g.step, b.data(), cb.data());
    overshoots += g.step * std::sqrt(plain_squares(ca, cb)) > distance(a, b);
  }
  EXPECT_GT(overshoots, 0);
}

TEST(CoarseCodes, KernelsEqualThePlainSumForEveryRowLength) {
  plm::Random rng(7);
  auto code = [](plm::Random& r) { return r.below(coarse::kLevels + 1); };
  for (int chunks = 1; chunks <= 10; ++chunks) {  // 9 and 10: past the AVX2 kernels' table
    const int stride = 32 * chunks, rows = 37;      // not a multiple of 4: the tail
    std::vector<uint8_t> codes(static_cast<size_t>(rows) * stride), q(stride);
    for (auto& c : codes) c = static_cast<uint8_t>(code(rng));
    for (auto& c : q) c = static_cast<uint8_t>(code(rng));
    // Extremes: all 127 against all 0 (the largest products and sums).
    std::fill(codes.begin(), codes.begin() + stride, coarse::kLevels);
    std::vector<int32_t> norms(rows);
    for (int r = 0; r < rows; ++r) norms[r] = coarse::squared_norm(codes.data() + static_cast<size_t>(r) * stride, stride);
    const coarse::CodeRows block{codes.data(), norms.data(), stride};
    const int32_t qn = coarse::squared_norm(q.data(), stride);
    std::vector<int> idx = {36, 0, 5, 5, 17, 2, 33};
    std::vector<int32_t> fast(rows), portable(rows), fast_at(idx.size()), portable_at(idx.size());
    coarse::squared_distances(block, rows, nullptr, q.data(), qn, fast.data());
    coarse::squared_distances_portable(block, rows, nullptr, q.data(), qn, portable.data());
    coarse::squared_distances(block, static_cast<int>(idx.size()), idx.data(), q.data(), qn, fast_at.data());
    coarse::squared_distances_portable(block, static_cast<int>(idx.size()), idx.data(), q.data(), qn, portable_at.data());
    for (int r = 0; r < rows; ++r) {
      const std::vector<uint8_t> row(codes.begin() + r * stride, codes.begin() + (r + 1) * stride);
      ASSERT_EQ(portable[r], plain_squares(row, q)) << chunks << " chunks, row " << r;
      ASSERT_EQ(fast[r], portable[r]) << chunks << " chunks, row " << r;
    }
    for (size_t i = 0; i < idx.size(); ++i) {
      ASSERT_EQ(portable_at[i], portable[idx[i]]) << chunks << " chunks, index " << i;
      ASSERT_EQ(fast_at[i], portable[idx[i]]) << chunks << " chunks, index " << i;
    }
  }
}

}  // namespace
