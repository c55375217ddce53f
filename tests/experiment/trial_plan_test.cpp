// Trial plans: determinism, distinct walkers, the balanced design's evenness.
#include "experiment/trial_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

using namespace plm::experiment;

namespace {

std::vector<std::string> ids21() {
  std::vector<std::string> v;
  for (int i = 1; i <= 14; ++i) v.push_back("M" + std::to_string(i));
  for (int i = 1; i <= 7; ++i) v.push_back("F" + std::to_string(i));
  return v;
}

PlanRequest request(const std::string& design, long long seed, int slots) {
  PlanRequest r;
  r.walker_ids = ids21();
  r.design = design;
  r.seed = seed;
  r.slots = slots;
  return r;
}

// max - min of pair co-occurrence over all pairs of the set, first n screens.
int pair_spread(const std::vector<plm::schema::PlannedScreen>& plan, int n) {
  std::map<std::pair<std::string, std::string>, int> count;
  auto all = ids21();
  for (size_t a = 0; a < all.size(); ++a)
    for (size_t b = a + 1; b < all.size(); ++b) count[{std::min(all[a], all[b]), std::max(all[a], all[b])}] = 0;
  for (int s = 0; s < n; ++s)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const auto& x = plan[size_t(s)].walkers[size_t(i)];
        const auto& y = plan[size_t(s)].walkers[size_t(j)];
        ++count[{std::min(x, y), std::max(x, y)}];
      }
  int lo = 1 << 30, hi = 0;
  for (const auto& [k, c] : count) lo = std::min(lo, c), hi = std::max(hi, c);
  return hi - lo;
}

int position_spread(const std::vector<plm::schema::PlannedScreen>& plan, int n) {
  std::map<std::pair<std::string, int>, int> count;
  for (const auto& id : ids21())
    for (int p = 0; p < 4; ++p) count[{id, p}] = 0;
  for (int s = 0; s < n; ++s)
    for (int p = 0; p < 4; ++p) ++count[{plan[size_t(s)].walkers[size_t(p)], p}];
  int lo = 1 << 30, hi = 0;
  for (const auto& [k, c] : count) lo = std::min(lo, c), hi = std::max(hi, c);
  return hi - lo;
}

}  // namespace

TEST(TrialPlan, SameSeedSamePlanOtherSeedOtherPlan) {
  for (std::string design : {"random", "balanced"}) {
    auto a = *make_plan(request(design, 5, 189));
    auto b = *make_plan(request(design, 5, 189));
    auto c = *make_plan(request(design, 6, 189));
    ASSERT_EQ(a.size(), 189u);
    int differ = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].walkers, b[i].walkers);
      EXPECT_EQ(a[i].phases, b[i].phases);
      differ += a[i].walkers != c[i].walkers;
    }
    EXPECT_GT(differ, 100) << design;
  }
}

TEST(TrialPlan, LongerPlanExtendsShorterOne) {
  for (std::string design : {"random", "balanced"}) {
    auto a = *make_plan(request(design, 9, 63));
    auto b = *make_plan(request(design, 9, 200));
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].walkers, b[i].walkers);
  }
}

TEST(TrialPlan, FourDistinctWalkersAndPhasesInUnitInterval) {
  for (std::string design : {"random", "balanced"}) {
    auto plan = *make_plan(request(design, 1, 500));
    for (const auto& p : plan) {
      std::set<std::string> u(p.walkers.begin(), p.walkers.end());
      EXPECT_EQ(u.size(), 4u);
      for (double ph : p.phases) {
        EXPECT_GE(ph, 0.0);
        EXPECT_LT(ph, 1.0);
      }
    }
  }
}

TEST(TrialPlan, PracticeSlotsAreFlaggedAndDoNotChangeTheRealPlan) {
  PlanRequest r = request("random", 3, 20);
  auto without = *make_plan(r);
  r.practice_slots = 5;
  auto with = *make_plan(r);
  ASSERT_EQ(with.size(), 25u);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(with[size_t(i)].practice);
  for (int i = 0; i < 20; ++i) {
    EXPECT_FALSE(with[size_t(5 + i)].practice);
    EXPECT_EQ(with[size_t(5 + i)].slot, i);
    EXPECT_EQ(with[size_t(5 + i)].walkers, without[size_t(i)].walkers);
  }
}

TEST(TrialPlan, BalancedSpreadsPairsEvenlyAndRandomDoesNot) {
  // 63 screens x 6 pairs = 378 over 210 pairs: every pair 1 or 2 times is possible.
  int balanced_worst = 0, random_best = 1 << 30;
  for (long long seed = 1; seed <= 5; ++seed) {
    auto b = *make_plan(request("balanced", seed, 189));
    auto r = *make_plan(request("random", seed, 189));
    balanced_worst = std::max(balanced_worst, pair_spread(b, 63));
    random_best = std::min(random_best, pair_spread(r, 63));
    EXPECT_LE(position_spread(b, 63), 1) << "seed " << seed;
  }
  EXPECT_LE(balanced_worst, 1);
  EXPECT_GE(random_best, 3);  // negative control: random is far less even
}

TEST(TrialPlan, BadRequestsAreErrors) {
  PlanRequest r = request("latin", 1, 10);
  EXPECT_FALSE(make_plan(r).ok());
  r = request("random", 1, 10);
  r.walker_ids = {"A", "B", "C"};
  EXPECT_FALSE(make_plan(r).ok());
  r.walker_ids = {"A", "B", "C", "A"};
  EXPECT_FALSE(make_plan(r).ok());
}
