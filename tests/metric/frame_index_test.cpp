// FrameIndex: the k nearest frames against a brute-force double-precision
// reference (Metric's own evaluation) on random frames and on the procedural
// walkers' frames; the pruned search against the full scan; ties, k beyond
// the database, an empty database and bad input; and a negative control: the
// checker rejects answers that are the k-th best instead of the best.
#include "metric/frame_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "runtime_fixtures.h"

namespace {

using plm::Component;
using plm::Shaping;
using plm::testing::ramp_weights;

constexpr double kRel = 1e-5;  // float against double (tests/metric/frame_metric_test.cpp)

// "" when `got` is a correct answer to a k-nearest query whose double
// distances to every database frame are `ref`, else what is wrong: the right
// count, distinct frames, ascending distances, each distance the frame's own
// (to kRel), and rank r holding a frame whose true distance is the r-th
// smallest (to kRel, so near-ties may swap).
std::string check(const std::vector<plm::FrameMatch>& got, const std::vector<double>& ref, int k) {
  const size_t want = std::min<size_t>(k, ref.size());
  if (got.size() != want) return "returned " + std::to_string(got.size()) + " frames, want " + std::to_string(want);
  std::vector<double> sorted = ref;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> seen;
  for (size_t r = 0; r < got.size(); ++r) {
    const int f = got[r].frame;
    if (f < 0 || f >= static_cast<int>(ref.size())) return "frame " + std::to_string(f) + " outside the database";
    if (std::find(seen.begin(), seen.end(), f) != seen.end()) return "frame " + std::to_string(f) + " twice";
    seen.push_back(f);
    if (r > 0 && got[r].distance < got[r - 1].distance) return "not ascending at rank " + std::to_string(r);
    const double tol = kRel * ref[f] + 1e-9;
    if (std::abs(got[r].distance - ref[f]) > tol) return "rank " + std::to_string(r) + ": distance is not its frame's";
    if (std::abs(ref[f] - sorted[r]) > kRel * sorted[r] + 1e-9)
      return "rank " + std::to_string(r) + " holds frame " + std::to_string(f) + " at " + std::to_string(ref[f]) +
             ", the " + std::to_string(r) + "-th best is " + std::to_string(sorted[r]);
  }
  return "";
}

plm::FrameIndex index_of(const plm::Metric& m, const plm::FrameFeatures& db, bool prune = true) {
  auto fm = plm::FrameMetric::from_metric(m);
  EXPECT_TRUE(fm.ok());
  plm::FrameIndexOptions o;
  o.prune = prune;
  auto ix = plm::FrameIndex::build(*fm, db, o);
  EXPECT_TRUE(ix.ok()) << ix.error().to_string();
  return std::move(*ix);
}

std::vector<double> reference(const plm::Metric& m, const plm::WalkerFeatures& q, int i, const plm::WalkerFeatures& db) {
  std::vector<double> d(db.samples);
  for (int f = 0; f < db.samples; ++f) d[f] = plm::testing::reference_distance(m, q, i, db, f);
  return d;
}

// Metrics the index is checked under: pruned by squared terms, by Manhattan
// terms, by both (with a sigmoid angle term added unpruned), not pruned at
// all, by squared terms of all three components, and by Manhattan angles.
std::vector<std::pair<std::string, plm::Metric>> metrics() {
  using plm::testing::metric_of;
  return {
      {"positions+velocities squared",
       metric_of({{Component::positions, Shaping::squared, 1, 0.5, ramp_weights()},
                  {Component::velocities, Shaping::squared, 1, 2.0, ramp_weights()}})},
      {"positions manhattan", metric_of({{Component::positions, Shaping::manhattan, 1, 1, ramp_weights()}})},
      {"all three, mixed",
       metric_of({{Component::angles, Shaping::sigmoid, 1, 1, ramp_weights()},
                  {Component::positions, Shaping::squared, 1, 1, ramp_weights()},
                  {Component::velocities, Shaping::manhattan, 1, 1, ramp_weights()}})},
      {"angles power (full scan)", metric_of({{Component::angles, Shaping::power, 1.5, 1, ramp_weights()}})},
      {"all three squared",
       metric_of({{Component::angles, Shaping::squared, 1, 0.7, ramp_weights()},
                  {Component::positions, Shaping::squared, 1, 1, ramp_weights()},
                  {Component::velocities, Shaping::squared, 1, 3, ramp_weights()}})},
      {"angles manhattan", metric_of({{Component::angles, Shaping::manhattan, 1, 1, ramp_weights()}})},
  };
}

TEST(FrameIndex, NearestFramesOfRandomDataMatchTheDoubleReference) {
  const plm::WalkerFeatures db = plm::testing::random_features(1500, 21, 11);
  const plm::WalkerFeatures queries = plm::testing::random_features(6, 21, 12);
  const plm::FrameFeatures fdb = plm::pack_features(db), fq = plm::pack_features(queries);
  for (const auto& [name, m] : metrics()) {
    const plm::FrameIndex ix = index_of(m, fdb);
    for (int q = 0; q < queries.samples; ++q) {
      auto got = ix.nearest(fq, q, 10);
      ASSERT_TRUE(got.ok());
      EXPECT_EQ(check(*got, reference(m, queries, q, db), 10), "") << name << " query " << q;
    }
  }
}

// The procedural walkers' native frames: the first `count` walkers form the
// database, the next ones give queries the database does not hold.
struct WalkData {
  std::vector<plm::Walker> walkers;
  plm::WalkerFeatures db;  // every native frame of the database walkers, one sample each
  plm::FrameFeatures fdb;
  std::vector<plm::WalkerFeatures> held_out;
};

const WalkData& walk_data() {
  static const WalkData d = [] {
    WalkData w;
    w.walkers = plm::testing::procedural_walkers(24);
    for (int i = 0; i < 20; ++i) {
      const plm::WalkerFeatures f = plm::testing::native_frames(w.walkers[i]);
      w.db.samples += f.samples;
      w.db.rotations.insert(w.db.rotations.end(), f.rotations.begin(), f.rotations.end());
      w.db.positions.insert(w.db.positions.end(), f.positions.begin(), f.positions.end());
      w.db.velocities.insert(w.db.velocities.end(), f.velocities.begin(), f.velocities.end());
      w.fdb.append(plm::pack_frames(w.walkers[i]));
    }
    for (int i = 20; i < 24; ++i) w.held_out.push_back(plm::testing::native_frames(w.walkers[i]));
    return w;
  }();
  return d;
}

TEST(FrameIndex, NearestFramesOfWalksMatchTheDoubleReference) {
  const WalkData& w = walk_data();
  ASSERT_GT(w.fdb.frames(), 2000);
  for (const auto& [name, m] : metrics()) {
    const plm::FrameIndex ix = index_of(m, w.fdb);
    for (const plm::WalkerFeatures& q : w.held_out) {
      const plm::FrameFeatures fq = plm::pack_features(q);
      for (int i : {0, q.samples / 3, q.samples - 1}) {
        auto got = ix.nearest(fq, i, 10);
        ASSERT_TRUE(got.ok());
        EXPECT_EQ(check(*got, reference(m, q, i, w.db), 10), "") << name << " frame " << i;
      }
    }
    // A frame of the database finds itself first, at distance 0.
    auto self = ix.nearest(w.fdb, 1234, 3);
    ASSERT_TRUE(self.ok());
    EXPECT_EQ((*self)[0].frame, 1234) << name;
    EXPECT_EQ((*self)[0].distance, 0.0f) << name;
  }
}

TEST(FrameIndex, PrunedSearchReturnsExactlyTheFullScansAnswer) {
  const WalkData& w = walk_data();
  for (const auto& [name, m] : metrics()) {
    const plm::FrameIndex pruned = index_of(m, w.fdb, true), full = index_of(m, w.fdb, false);
    for (const plm::WalkerFeatures& q : w.held_out) {
      const plm::FrameFeatures fq = plm::pack_features(q);
      for (int i = 0; i < q.samples; i += 17)
        for (int k : {1, 10, 50}) {
          auto a = pruned.nearest(fq, i, k), b = full.nearest(fq, i, k);
          ASSERT_TRUE(a.ok() && b.ok());
          ASSERT_EQ(a->size(), b->size());
          for (size_t r = 0; r < a->size(); ++r) {
            EXPECT_EQ((*a)[r].frame, (*b)[r].frame) << name << " k " << k << " rank " << r;
            EXPECT_EQ((*a)[r].distance, (*b)[r].distance) << name << " k " << k << " rank " << r;
          }
        }
    }
  }
}

TEST(FrameIndex, BoundsPruneMostFramesOfWalks) {
  // Not a timing: the count of full evaluations. With squared position and
  // velocity terms a query of a walk evaluates a small share of the database.
  const WalkData& w = walk_data();
  const plm::FrameIndex ix = index_of(metrics()[0].second, w.fdb);
  EXPECT_EQ(ix.pruning_terms(), "positions squared, velocities squared");
  const plm::FrameFeatures fq = plm::pack_features(w.held_out[0]);
  plm::FrameQueryStats st;
  long evaluated = 0;
  for (int i = 0; i < fq.frames(); i += 10) {
    ASSERT_TRUE(ix.nearest(fq, i, 10, &st).ok());
    evaluated += st.evaluated;
  }
  const double share = static_cast<double>(evaluated) / ((fq.frames() + 9) / 10) / w.fdb.frames();
  EXPECT_LT(share, 0.1);
  // So do squared angles (through q qᵀ), with the other components.
  const plm::FrameIndex angles = index_of(metrics()[4].second, w.fdb);
  EXPECT_EQ(angles.pruning_terms(), "angles squared, positions squared, velocities squared");
  evaluated = 0;
  for (int i = 0; i < fq.frames(); i += 10) {
    ASSERT_TRUE(angles.nearest(fq, i, 10, &st).ok());
    evaluated += st.evaluated;
  }
  EXPECT_LT(static_cast<double>(evaluated) / ((fq.frames() + 9) / 10) / w.fdb.frames(), 0.1);
  // The full scan evaluates every frame.
  const plm::FrameIndex full = index_of(metrics()[3].second, w.fdb);
  EXPECT_EQ(full.pruning_terms(), "");
  ASSERT_TRUE(full.nearest(fq, 0, 10, &st).ok());
  EXPECT_EQ(st.evaluated, w.fdb.frames());
}

TEST(FrameIndex, ScreenTermRulesOutMostFramesTheBoundsKeepInAMixedMetric) {
  // Mixed: a sigmoid angle term (no bound), squared positions and Manhattan
  // velocities. The bounds alone keep many frames; the screen (the largest
  // term, exact) leaves few for a full evaluation. Not a timing: counts.
  const WalkData& w = walk_data();
  const plm::FrameIndex ix = index_of(metrics()[2].second, w.fdb);
  const plm::FrameFeatures fq = plm::pack_features(w.held_out[1]);
  plm::FrameQueryStats st;
  long evaluated = 0, screened = 0, queries = 0;
  for (int i = 0; i < fq.frames(); i += 10, ++queries) {
    ASSERT_TRUE(ix.nearest(fq, i, 10, &st).ok());
    evaluated += st.evaluated, screened += st.screened;
  }
  EXPECT_GT(screened, 0);
  EXPECT_LT(static_cast<double>(evaluated) / queries / w.fdb.frames(), 0.05);
  EXPECT_LT(evaluated, screened / 4);
}

TEST(FrameIndex, UnstructuredDataPastTheGiveUpPointMatchesTheFullScan) {
  // Random frames: the bounds rule out little, so after 8192 bounded frames
  // a query screens the rest in memory order. Same frames and same floats
  // as the full scan, for every metric (screened or not).
  const plm::FrameFeatures fdb = plm::pack_features(plm::testing::random_features(12000, 21, 21));
  const plm::FrameFeatures fq = plm::pack_features(plm::testing::random_features(4, 21, 22));
  for (const auto& [name, m] : metrics()) {
    const plm::FrameIndex pruned = index_of(m, fdb, true), full = index_of(m, fdb, false);
    for (int q = 0; q < fq.frames(); ++q) {
      plm::FrameQueryStats st;
      auto a = pruned.nearest(fq, q, 10, &st), b = full.nearest(fq, q, 10);
      ASSERT_TRUE(a.ok() && b.ok());
      ASSERT_EQ(a->size(), b->size());
      for (size_t r = 0; r < a->size(); ++r) {
        EXPECT_EQ((*a)[r].frame, (*b)[r].frame) << name << " query " << q << " rank " << r;
        EXPECT_EQ((*a)[r].distance, (*b)[r].distance) << name << " query " << q << " rank " << r;
      }
      if (!pruned.pruning_terms().empty()) {
        EXPECT_LT(st.bounded, fdb.frames()) << name << ": did not give up walking";
      }
    }
  }
}

TEST(FrameIndex, CoarseCodesLeaveFewRandomFramesForTheFloatRows) {
  // Past the give-up point a query reads the coarse codes (a byte per
  // coordinate) of every frame left; only the few frames their bound keeps
  // have their float rows read (the screen term, or the full distance).
  // Without the coarse bound every frame left is screened. Not a timing: counts.
  const plm::FrameFeatures fdb = plm::pack_features(plm::testing::random_features(40000, 21, 23));
  const plm::FrameFeatures fq = plm::pack_features(plm::testing::random_features(5, 21, 24));
  const plm::FrameIndex ix = index_of(metrics()[0].second, fdb);  // positions + velocities squared
  for (int q = 0; q < fq.frames(); ++q) {
    plm::FrameQueryStats st;
    ASSERT_TRUE(ix.nearest(fq, q, 10, &st).ok());
    EXPECT_GT(st.coarse, fdb.frames() / 2) << "query " << q;
    EXPECT_LT(st.screened + st.evaluated, fdb.frames() / 50) << "query " << q;
  }
}

TEST(FrameIndex, TiesGoToTheLowerDatabaseIndex) {
  // Frame 5's pose repeated at 17 and 40, the query equal to it: the three
  // copies come first at distance 0, in database order; a database of one
  // pose repeated gives the first k frames.
  plm::WalkerFeatures db = plm::testing::random_features(60, 21, 21);
  for (int f : {17, 40}) {
    db.rotations[f] = db.rotations[5];
    db.positions[f] = db.positions[5];
    db.velocities[f] = db.velocities[5];
  }
  const plm::FrameFeatures fdb = plm::pack_features(db);
  for (const auto& [name, m] : metrics())
    for (bool prune : {true, false}) {
      const plm::FrameIndex ix = index_of(m, fdb, prune);
      auto got = ix.nearest(fdb, 40, 4);
      ASSERT_TRUE(got.ok());
      ASSERT_EQ(got->size(), 4u);
      EXPECT_EQ((*got)[0].frame, 5) << name;
      EXPECT_EQ((*got)[1].frame, 17) << name;
      EXPECT_EQ((*got)[2].frame, 40) << name;
      EXPECT_EQ((*got)[2].distance, 0.0f) << name;
      EXPECT_GT((*got)[3].distance, 0.0f) << name;
    }
  const plm::FrameFeatures same = plm::pack_features(plm::testing::random_features(1, 21, 3)).subset(std::vector<int>(50, 0));
  for (bool prune : {true, false}) {
    auto got = index_of(metrics()[2].second, same, prune).nearest(same, 7, 5);
    ASSERT_TRUE(got.ok());
    for (int r = 0; r < 5; ++r) EXPECT_EQ((*got)[r].frame, r);
  }
}

TEST(FrameIndex, KBeyondTheDatabaseReturnsEveryFrameInOrder) {
  const plm::WalkerFeatures db = plm::testing::random_features(7, 21, 31), q = plm::testing::random_features(1, 21, 32);
  for (const auto& [name, m] : metrics()) {
    auto got = index_of(m, plm::pack_features(db)).nearest(plm::pack_features(q), 0, 100);
    ASSERT_TRUE(got.ok());
    EXPECT_EQ(check(*got, reference(m, q, 0, db), 100), "") << name;
  }
}

TEST(FrameIndex, EmptyDatabaseHasNoNearestFrames) {
  const plm::Metric m = metrics()[0].second;
  for (const plm::FrameFeatures& empty : {plm::FrameFeatures(), plm::FrameFeatures(0, 21)}) {
    const plm::FrameIndex ix = index_of(m, empty);
    EXPECT_EQ(ix.size(), 0);
    auto got = ix.nearest(plm::FrameFeatures(1, 21), 0, 10);
    ASSERT_TRUE(got.ok());
    EXPECT_TRUE(got->empty());
  }
}

TEST(FrameIndex, BadInputIsAnError) {
  const plm::Metric m = metrics()[2].second;
  const plm::FrameFeatures db = plm::pack_features(plm::testing::random_features(30, 21, 41));
  const plm::FrameIndex ix = index_of(m, db);
  for (int k : {0, -3}) {
    auto r = ix.nearest(db, 0, k);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().to_string().find("k must be >= 1"), std::string::npos);
  }
  auto joints = ix.nearest(plm::FrameFeatures(2, 20), 0, 5);
  ASSERT_FALSE(joints.ok());
  EXPECT_NE(joints.error().to_string().find("metric is for 21 joints, frames have 20"), std::string::npos);
  EXPECT_FALSE(ix.nearest(db, 30, 5).ok());
  EXPECT_FALSE(ix.nearest(db, -1, 5).ok());
  auto fm = plm::FrameMetric::from_metric(m);
  EXPECT_FALSE(plm::FrameIndex::build(*fm, plm::FrameFeatures(3, 22)).ok());
  plm::FrameIndexOptions o;
  o.projection_dims = 0;
  EXPECT_FALSE(plm::FrameIndex::build(*fm, db, o).ok());
  plm::WalkerFeatures bad = plm::testing::random_features(5, 21, 42);
  bad.positions[2][4].x() = NAN;
  EXPECT_FALSE(plm::FrameIndex::build(*fm, plm::pack_features(bad)).ok());
}

TEST(FrameIndex, CheckerRejectsTheKthBestInPlaceOfTheBest) {
  // Negative control of check(): a correct answer passes; the same answer
  // shifted by one rank (the k-th best first) or reversed fails.
  const WalkData& w = walk_data();
  const plm::Metric m = metrics()[0].second;
  const plm::FrameIndex ix = index_of(m, w.fdb);
  const plm::FrameFeatures fq = plm::pack_features(w.held_out[1]);
  auto got = ix.nearest(fq, 5, 11);
  ASSERT_TRUE(got.ok());
  const std::vector<double> ref = reference(m, w.held_out[1], 5, w.db);
  ASSERT_EQ(check(*got, ref, 11), "");
  std::vector<plm::FrameMatch> kth(got->begin() + 1, got->end());  // ranks 1..10 as the answer for k = 10
  EXPECT_NE(check(kth, ref, 10), "");
  std::vector<plm::FrameMatch> reversed(got->rbegin(), got->rend());
  EXPECT_NE(check(reversed, ref, 11), "");
}

}  // namespace
