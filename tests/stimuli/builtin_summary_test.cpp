#include "stimuli/builtin/builtin_summary.h"

#include <gtest/gtest.h>

#include "stimuli/procedural_walker.h"

namespace plm {
namespace {

const StimulusSet& generated21() {
  static const StimulusSet s = *builtin_stimulus_set("default21");
  return s;
}

// The baked summary is what the generator gives now: every id, label and
// style value to the bit, the content hash over the frames and the metadata
// text a session stores.
TEST(BuiltinSummary, IsTheSummaryOfTheSetTheGeneratorGives) {
  auto baked = builtin_stimulus_set_summary("default21");
  ASSERT_TRUE(baked.ok()) << baked.error().to_string();
  const StimulusSet& set = generated21();
  EXPECT_EQ(baked->name, "default21");
  EXPECT_EQ(baked->style_names, set.style_names);
  ASSERT_EQ(baked->walkers.size(), 21u);
  for (size_t i = 0; i < set.walkers.size(); ++i) {
    EXPECT_EQ(baked->walkers[i].id, set.walkers[i].id);
    EXPECT_EQ(baked->walkers[i].label, set.walkers[i].label);
    EXPECT_EQ(baked->walkers[i].style, set.walkers[i].style) << set.walkers[i].id;
  }
  EXPECT_EQ(baked->ids(), set.ids());
  EXPECT_EQ(baked->hash, compute_stimulus_set_hash(set));
  EXPECT_EQ(baked->walker_metadata, walker_metadata(set));
}

// Negative control: the comparison above sees a set that drifted by one
// rotation in one frame (the hash) or one frame fewer (the metadata).
TEST(BuiltinSummary, ADriftedSetDoesNotMatchIt) {
  auto baked = *builtin_stimulus_set_summary("default21");
  StimulusSet moved = generated21();
  Quat& q = moved.walkers[5].loop.frames[10].local_rotations[3];
  q = (q * Quat(Eigen::AngleAxisd(1e-9, Vec3::UnitX()))).normalized();
  EXPECT_NE(compute_stimulus_set_hash(moved), baked.hash);
  StimulusSet shorter = generated21();
  shorter.walkers[0].loop.frames.pop_back();
  EXPECT_NE(walker_metadata(shorter), baked.walker_metadata);
}

TEST(BuiltinSummary, UnknownNameIsAnErrorNamingTheBuiltInSets) {
  auto r = builtin_stimulus_set_summary("default22");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "default22");
  EXPECT_NE(r.error().message.find("default21"), std::string::npos);
}

// summarize() of any set: ids in order, styles, the stored hash and metadata.
TEST(StimulusSetSummary, SummarizeKeepsTheSetsOrderHashAndMetadata) {
  StimulusSet set = generated21();
  std::swap(set.walkers[0], set.walkers[20]);
  set.hash = compute_stimulus_set_hash(set);
  const StimulusSetSummary s = summarize(set);
  EXPECT_EQ(s.ids().front(), "F7");
  EXPECT_EQ(s.ids().back(), "M1");
  EXPECT_EQ(s.walkers.front().style, set.walkers.front().style);
  EXPECT_EQ(s.hash, set.hash);
  EXPECT_NE(s.hash, generated21().hash);
  EXPECT_EQ(s.walker_metadata, walker_metadata(set));
}

}  // namespace
}  // namespace plm
