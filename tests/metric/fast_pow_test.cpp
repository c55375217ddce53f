// metric/fast_pow.h against double std::pow: the stated error bound over the
// range the fit's tables use and beyond, its zero and underflow rules, and
// the AVX2 build against the portable one bit for bit.
#include "metric/fast_pow.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace {

const std::vector<float> kExponents = {0.01f, 0.1f, 0.3f, 0.5f, 0.7f, 1.0f, 1.5f, 2.0f, 3.7f, 4.0f};

// Log-uniform values from 1e-30 to 1e4, and the mantissa's edges: exact
// powers of two and either side of √2, where ln m changes branch.
std::vector<float> test_values() {
  std::vector<float> u;
  for (int i = 0; i <= 20000; ++i) u.push_back(static_cast<float>(std::pow(10.0, -30.0 + 34.0 * i / 20000.0)));
  for (int e = -20; e <= 10; ++e)
    for (float m : {1.0f, 1.41421354f, 1.41421366f, 1.9999999f, 0.70710677f})
      u.push_back(std::ldexp(m, e));
  return u;
}

// The header's bound, relative: 2e-7·(1 + |n ln u|).
double scaled_error(float got, float u, float n) {
  const double want = std::pow(static_cast<double>(u), static_cast<double>(n));
  return std::abs(got - want) / want / (1.0 + std::abs(n * std::log(static_cast<double>(u))));
}

std::vector<float> raised(const std::vector<float>& u, float n) {
  std::vector<float> out(u.size());
  plm::kernels::pow_positive(u.data(), out.data(), static_cast<int>(u.size()), n);
  return out;
}

TEST(FastPow, MatchesDoublePowWithinItsStatedBound) {
  const std::vector<float> u = test_values();
  for (float n : kExponents) {
    const std::vector<float> got = raised(u, n);
    double worst = 0;
    for (size_t i = 0; i < u.size(); ++i) {
      if (n * std::log(static_cast<double>(u[i])) < -87) continue;  // underflows to 0 by design
      worst = std::max(worst, scaled_error(got[i], u[i], n));
    }
    EXPECT_LT(worst, 2e-7) << "n = " << n;
  }
}

// Negative control: the bound is tight enough to see an exponent off by one
// part in a million, so the test above would see a kernel that far off.
TEST(FastPow, TheBoundSeesAnExponentOffByAMillionth) {
  const std::vector<float> u = test_values();
  double worst = 0;
  for (float x : u) {
    const float off = static_cast<float>(std::pow(static_cast<double>(x), 0.7 * (1 + 1e-6)));
    if (std::isfinite(off) && off > 0) worst = std::max(worst, scaled_error(off, x, 0.7f));
  }
  EXPECT_GT(worst, 2e-7);
}

TEST(FastPow, ZeroTinyAndUnderflowGiveZeroAndOneStaysOne) {
  const std::vector<float> u = {0.0f, 1e-40f, 1e-30f, 1.0f, 1e-30f, 1.0f, 0.0f};
  const std::vector<float> got = raised(u, 4.0f);  // (1e-30)⁴ is below the normal range
  EXPECT_EQ(got[0], 0.0f);
  EXPECT_EQ(got[1], 0.0f) << "subnormal input counts as 0";
  EXPECT_EQ(got[2], 0.0f) << "n ln u < -87 underflows to 0";
  EXPECT_EQ(got[3], 1.0f);
  EXPECT_EQ(got[4], 0.0f);
  EXPECT_EQ(got[5], 1.0f);
  EXPECT_EQ(got[6], 0.0f);
  // Small n keeps tiny values finite and nonzero: (1e-30)^0.01 = 0.501.
  EXPECT_NEAR(raised({1e-30f}, 0.01f)[0], 0.50118723, 1e-6);
}

TEST(FastPow, InPlaceAndEveryTailLengthAgree) {
  const std::vector<float> u = test_values();
  const std::vector<float> whole = raised(u, 0.7f);
  for (int count = 0; count <= 19; ++count) {
    std::vector<float> part(u.begin() + 100, u.begin() + 100 + count);
    plm::kernels::pow_positive(part.data(), part.data(), count, 0.7f);
    for (int i = 0; i < count; ++i) ASSERT_EQ(part[i], whole[100 + i]) << count << " " << i;
  }
}

TEST(FastPow, RunTimeChoiceAndPortableBuildGiveTheSameBits) {
  const std::vector<float> u = test_values();
  for (float n : kExponents) {
    const std::vector<float> fast = raised(u, n);
    std::vector<float> portable(u.size());
    plm::kernels::pow_positive_portable(u.data(), portable.data(), static_cast<int>(u.size()), n);
    ASSERT_EQ(std::memcmp(fast.data(), portable.data(), u.size() * sizeof(float)), 0) << "n = " << n;
  }
}

}  // namespace
