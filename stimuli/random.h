#pragma once
// Seeded random draws that are the same on every platform, for every seeded
// computation of plm (trial plans, simulated observers, k-means, split-half
// reliability, bootstraps, fit starts, the triangle null): "same seed, same
// result" must hold across standard libraries. std::mt19937_64's output is
// fixed by the standard, but std::uniform_*_distribution, normal_distribution
// and std::shuffle are not, so the draws are written here.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace plm {

class Random {
 public:
  explicit Random(std::uint64_t seed = 0) : g_(seed) {}
  // An independent stream of one seed (trial plans: real and practice trials).
  Random(long long seed, std::uint64_t stream) {
    std::seed_seq s{std::uint32_t(std::uint64_t(seed)), std::uint32_t(std::uint64_t(seed) >> 32),
                    std::uint32_t(stream), std::uint32_t(stream >> 32)};
    g_.seed(s);
  }
  void seed(std::uint64_t seed) { g_.seed(seed); }
  void seed(std::seed_seq& s) { g_.seed(s); }

  std::uint64_t bits() { return g_(); }
  // Uniform in [0, 1) from the top 53 bits (every double equally spaced).
  double unit() { return double(g_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  // Uniform integer in [0, n), n >= 1, by rejection so every value is equally likely.
  int below(int n) { return int(below64(std::uint64_t(n))); }
  std::uint64_t below64(std::uint64_t n) {
    const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t limit = max - max % n;
    std::uint64_t x;
    do x = g_(); while (x >= limit);
    return x % n;
  }
  // Standard normal by Box-Muller (one value per two draws); 1 - u keeps the log finite.
  double gaussian() {
    const double u = 1.0 - unit(), v = unit();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
  }
  // Exponential with mean 1 by inversion.
  double exponential() { return -std::log(1.0 - unit()); }
  // Fisher-Yates, the same permutation everywhere.
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[size_t(below64(i))]);
  }

 private:
  std::mt19937_64 g_;
};

}  // namespace plm
