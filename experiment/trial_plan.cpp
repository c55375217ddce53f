#include "experiment/trial_plan.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>

#include "stimuli/random.h"

namespace plm::experiment {
namespace {

// Plans must be the same on every platform: portable draws (stimuli/random.h).
using Rng = Random;

constexpr std::uint64_t kRealStream = 1, kPracticeStream = 2;

std::array<double, 4> draw_phases(Rng& r) { return {r.unit(), r.unit(), r.unit(), r.unit()}; }

// Four distinct walkers uniformly at random, in random positions (partial
// Fisher-Yates over the indices).
std::array<int, 4> draw_random(Rng& r, int n) {
  std::vector<int> idx(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) idx[size_t(i)] = i;
  std::array<int, 4> out{};
  for (int k = 0; k < 4; ++k) {
    int j = k + r.below(n - k);
    std::swap(idx[size_t(k)], idx[size_t(j)]);
    out[size_t(k)] = idx[size_t(k)];
  }
  return out;
}

// Greedy balancing state: how often each pair met and each walker stood in
// each position so far.
struct Balance {
  int n;
  std::vector<int> pair, appear, pos;  // n*n, n, n*4
  std::vector<std::array<int, 4>> quads;  // all 4-subsets when enumerable
  explicit Balance(int n_) : n(n_), pair(size_t(n_ * n_)), appear(size_t(n_)), pos(size_t(n_ * 4)) {
    long long combos = (long long)n * (n - 1) * (n - 2) * (n - 3) / 24;
    if (combos <= 40000)
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
          for (int c = b + 1; c < n; ++c)
            for (int d = c + 1; d < n; ++d) quads.push_back({a, b, c, d});
  }
  int& p(int a, int b) { return pair[size_t(a * n + b)]; }
  bool even() const {
    auto spread_ok = [](const std::vector<int>& v, auto&& use) {
      int lo = 1 << 30, hi = -1;
      for (size_t i = 0; i < v.size(); ++i)
        if (use(i)) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
      return hi - lo <= 1;
    };
    auto off_diagonal = [&](size_t i) { return i / size_t(n) != i % size_t(n); };
    auto all = [](size_t) { return true; };
    return spread_ok(pair, off_diagonal) && spread_ok(appear, all) && spread_ok(pos, all);
  }
  // Pair counts dominate (the design's purpose), walker appearances break
  // ties. Costs grow geometrically with the excess over the current minimum,
  // so raising a pair (or walker) that is already ahead is avoided first.
  int pmin = 0, amin = 0;
  static long long steep(int excess, long long base) {
    static constexpr long long p8[7] = {1, 8, 64, 512, 4096, 32768, 262144};
    static constexpr long long p64[7] = {1, 64, 4096, 262144, 16777216, 1073741824, 68719476736};
    int e = std::clamp(excess, 0, 6);
    return base == 8 ? p8[e] : p64[e];
  }
  long long cost(const std::array<int, 4>& q) {
    long long pc = 0, ac = 0;
    for (int i = 0; i < 4; ++i) {
      ac += steep(appear[size_t(q[size_t(i)])] - amin, 8);
      for (int j = i + 1; j < 4; ++j) pc += steep(p(q[size_t(i)], q[size_t(j)]) - pmin, 64);
    }
    return pc * 100000 + ac;
  }
  std::array<int, 4> choose_set(Rng& r) {
    std::vector<std::array<int, 4>> best;
    long long best_cost = std::numeric_limits<long long>::max();
    auto consider = [&](const std::array<int, 4>& q) {
      long long c = cost(q);
      if (c < best_cost) best_cost = c, best.clear();
      if (c == best_cost) best.push_back(q);
    };
    if (!quads.empty()) {
      for (const auto& q : quads) consider(q);
    } else {
      // Too many subsets to enumerate: grow one walker at a time instead.
      std::array<int, 4> q{};
      for (int k = 0; k < 4; ++k) {
        long long bc = std::numeric_limits<long long>::max();
        std::vector<int> ties;
        for (int w = 0; w < n; ++w) {
          if (std::find(q.begin(), q.begin() + k, w) != q.begin() + k) continue;
          long long c = appear[size_t(w)];
          for (int i = 0; i < k; ++i) c += 1000LL * (1 + 2 * p(q[size_t(i)], w));
          if (c < bc) bc = c, ties.clear();
          if (c == bc) ties.push_back(w);
        }
        q[size_t(k)] = ties[size_t(r.below(int(ties.size())))];
      }
      consider(q);
    }
    return best[size_t(r.below(int(best.size())))];
  }
  std::array<int, 4> choose_positions(const std::array<int, 4>& set, Rng& r) {
    std::array<int, 4> perm{0, 1, 2, 3}, out{};
    std::vector<std::array<int, 4>> ties;
    long long bc = std::numeric_limits<long long>::max();
    do {
      // Squared counts so no walker piles up in one position.
      long long c = 0;
      for (int k = 0; k < 4; ++k) {
        int v = pos[size_t(set[size_t(perm[size_t(k)])] * 4 + k)];
        c += 2 * v + 1;
      }
      std::array<int, 4> a{};
      for (int k = 0; k < 4; ++k) a[size_t(k)] = set[size_t(perm[size_t(k)])];
      if (c < bc) bc = c, ties.clear();
      if (c == bc) ties.push_back(a);
    } while (std::next_permutation(perm.begin(), perm.end()));
    out = ties[size_t(r.below(int(ties.size())))];
    return out;
  }
  void add(const std::array<int, 4>& q) {
    for (int i = 0; i < 4; ++i) {
      ++appear[size_t(q[size_t(i)])];
      ++pos[size_t(q[size_t(i)] * 4 + i)];
      for (int j = 0; j < 4; ++j)
        if (i != j) ++p(q[size_t(i)], q[size_t(j)]);
    }
    pmin = 1 << 30;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) pmin = std::min(pmin, p(a, b));
    amin = *std::min_element(appear.begin(), appear.end());
  }
};

// Weighted change of the sums of squared counts when walker q[k] is replaced
// by w (pairs first, then appearances, then positions); applied when `apply`.
constexpr long long kWeightPair = 64, kWeightAppear = 4, kWeightPos = 1;

long long replace_walker(std::array<int, 4>& q, int k, int w, Balance& b) {
  int u = q[size_t(k)];
  long long d = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == k) continue;
    int v = q[size_t(i)];
    // (c+1)^2 - c^2 = 2c + 1 for the new pair, (c-1)^2 - c^2 = 1 - 2c for the old.
    d += kWeightPair * (2 * (b.p(w, v) - b.p(u, v)) + 2);
    --b.p(u, v), --b.p(v, u), ++b.p(w, v), ++b.p(v, w);
  }
  d += kWeightAppear * (2 * (b.appear[size_t(w)] - b.appear[size_t(u)]) + 2);
  d += kWeightPos * (2 * (b.pos[size_t(w * 4 + k)] - b.pos[size_t(u * 4 + k)]) + 2);
  --b.appear[size_t(u)], ++b.appear[size_t(w)];
  --b.pos[size_t(u * 4 + k)], ++b.pos[size_t(w * 4 + k)];
  q[size_t(k)] = w;
  return d;
}

bool holds(const std::array<int, 4>& q, int w) { return std::find(q.begin(), q.end(), w) != q.end(); }

// Hill climbing on one block of screens with three moves: replace a walker of
// a screen by one not on it; exchange the walkers at one position between two
// screens (keeps appearance and position counts); swap two positions. Changes
// that do not raise the cost are kept (sideways moves cross plateaus).
void improve(std::vector<std::array<int, 4>>& block, Balance& b, Rng& r) {
  if (block.empty()) return;
  const int iterations = 6000 * int(block.size());
  for (int it = 0; it < iterations; ++it) {
    // Every count within one of its minimum is as even as integers allow: done.
    if (it % 2048 == 0 && b.even()) break;
    auto& q = block[size_t(r.below(int(block.size())))];
    int move = r.below(3);
    if (move == 0) {
      int k = r.below(4), w = r.below(b.n), u = q[size_t(k)];
      if (holds(q, w)) continue;
      if (replace_walker(q, k, w, b) > 0) replace_walker(q, k, u, b);
    } else if (move == 1) {
      auto& o = block[size_t(r.below(int(block.size())))];
      int k = r.below(4), u = q[size_t(k)], v = o[size_t(k)];
      if (&o == &q || holds(q, v) || holds(o, u)) continue;
      long long d = replace_walker(q, k, v, b);
      d += replace_walker(o, k, u, b);
      if (d > 0) {
        replace_walker(o, k, v, b);
        replace_walker(q, k, u, b);
      }
    } else {
      int k1 = r.below(4), k2 = r.below(4);
      if (k1 == k2) continue;
      int x = q[size_t(k1)], y = q[size_t(k2)];
      auto P = [&](int w, int k) { return b.pos[size_t(w * 4 + k)]; };
      long long d = kWeightPos * (2 * (P(x, k2) - P(x, k1)) + 2 + 2 * (P(y, k1) - P(y, k2)) + 2);
      if (d > 0) continue;
      --b.pos[size_t(x * 4 + k1)], ++b.pos[size_t(x * 4 + k2)];
      --b.pos[size_t(y * 4 + k2)], ++b.pos[size_t(y * 4 + k1)];
      std::swap(q[size_t(k1)], q[size_t(k2)]);
    }
  }
}

void draw(std::vector<schema::PlannedScreen>& out, const std::vector<std::string>& ids, bool balanced,
          bool practice, int count, int block_size, Rng& r) {
  int n = int(ids.size());
  Balance bal(balanced ? n : 4);
  std::vector<std::array<int, 4>> quads;
  if (balanced) {
    // Whole blocks are drawn (and the tail cut off) so a longer plan extends a shorter one.
    int blocks = (count + block_size - 1) / block_size;
    for (int k = 0; k < blocks; ++k) {
      std::vector<std::array<int, 4>> block;
      for (int s = 0; s < block_size; ++s) {
        auto q = bal.choose_positions(bal.choose_set(r), r);
        bal.add(q);
        block.push_back(q);
      }
      improve(block, bal, r);
      quads.insert(quads.end(), block.begin(), block.end());
    }
  } else {
    for (int s = 0; s < count; ++s) quads.push_back(draw_random(r, n));
  }
  // Phases from their own stream, independent of the design's draws.
  Rng phase_rng(std::int64_t(r.bits()), 3);
  for (int s = 0; s < count; ++s) {
    const std::array<int, 4>& q = quads[size_t(s)];
    schema::PlannedScreen p;
    p.slot = s;
    p.practice = practice;
    for (int k = 0; k < 4; ++k) p.walkers[size_t(k)] = ids[size_t(q[size_t(k)])];
    p.phases = draw_phases(phase_rng);
    out.push_back(std::move(p));
  }
}

}  // namespace

int default_slot_count(const StudyConfig& c) { return 3 * c.trials; }
int default_practice_slot_count(const StudyConfig& c) { return 3 * c.practice_trials; }

Result<std::vector<schema::PlannedScreen>> make_plan(const PlanRequest& r) {
  if (r.design != "random" && r.design != "balanced")
    return InputError{"", "design", "unknown design \"" + r.design + "\" (expected random or balanced)"};
  if (r.balance_block < 1) return InputError{"", "balance_block", "must be at least 1"};
  if (r.walker_ids.size() < 4)
    return InputError{"", "stimulus set", "needs at least 4 walkers, has " + std::to_string(r.walker_ids.size())};
  std::set<std::string> unique(r.walker_ids.begin(), r.walker_ids.end());
  if (unique.size() != r.walker_ids.size()) return InputError{"", "stimulus set", "walker ids are not unique"};
  std::vector<schema::PlannedScreen> plan;
  plan.reserve(size_t(r.practice_slots + r.slots));
  // Practice screens use their own stream so the real plan does not depend on
  // the number of practice trials.
  Rng pr(r.seed, kPracticeStream);
  draw(plan, r.walker_ids, false, true, r.practice_slots, 1, pr);
  Rng rr(r.seed, kRealStream);
  draw(plan, r.walker_ids, r.design == "balanced", false, r.slots, r.balance_block, rr);
  return plan;
}

Result<std::vector<schema::PlannedScreen>> make_study_plan(const StudyConfig& c,
                                                           const std::vector<std::string>& walker_ids,
                                                           long long seed) {
  PlanRequest r;
  r.walker_ids = walker_ids;
  r.design = c.design;
  r.seed = seed;
  r.practice_slots = default_practice_slot_count(c);
  r.slots = default_slot_count(c);
  r.balance_block = c.trials;
  return make_plan(r);
}

}  // namespace plm::experiment
