// Plausibility of retargeted takes: the real walks and the built-in set pass;
// a Y-up file read as Z up, legs or arms swapped left/right and wrong units are
// refused with a message naming the cause and the option.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stimuli/bake.h"
#include "stimuli/bvh_import.h"
#include "stimuli/joint_map.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/retarget.h"
#include "stimuli/walk_check.h"
#include "synthetic_bvh.h"
#include "temp_dir.h"

namespace plm {
namespace {

namespace fs = std::filesystem;

using Scratch = plm_test::TempDir;  // a fresh folder, removed after the test

bool have_mocap() { return fs::exists(fs::path(PLM_MOCAP_DIR) / "MANIFEST.csv"); }

// Paths of every MANIFEST.csv row (first column).
std::vector<std::string> manifest_paths() {
  std::vector<std::string> rows;
  std::ifstream in(fs::path(PLM_MOCAP_DIR) / "MANIFEST.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) rows.push_back(line.substr(0, line.find(',')));
  return rows;
}

testing_bvh::SyntheticBvhOptions z_up_file() {
  testing_bvh::SyntheticBvhOptions o;
  o.z_up = true;
  return o;
}

void print(const char* what, const WalkMeasures& m) {
  std::printf("%-44s pelvis %.2f head %.2f ankles %.2f feet %.2f toe %5.1f twist %5.1f knee %.3f %.3f\n", what,
              m.pelvis_height, m.head_rise, m.ankle_drop, m.feet_offset, m.toe_angle, m.chest_twist, m.knee_bend[0],
              m.knee_bend[1]);
}

TEST(WalkCheckReal, EveryRealTakeWithAKnownSkeletonPasses) {
  if (!have_mocap()) GTEST_SKIP() << "shared mocap folder absent: " << PLM_MOCAP_DIR;
  int checked = 0;
  for (const std::string& rel : manifest_paths()) {
    const std::string path = (fs::path(PLM_MOCAP_DIR) / rel).string();
    auto bvh = import_bvh(path);
    ASSERT_TRUE(bvh.ok()) << bvh.error().to_string();
    auto map = detect_joint_map(bvh->clip.skeleton, rel);
    if (!map) continue;  // fairmotion's synthetic 4-joint chain is no human
    auto clip = retarget_to_mannequin(bvh->clip, *map);
    ASSERT_TRUE(clip.ok()) << clip.error().to_string();
    print(rel.c_str(), measure_walk(*clip));
    WalkContext c;
    c.units = bvh->unit_used;
    c.source_leg_m = source_leg_length(bvh->clip.skeleton, *map);
    c.convention = map->convention;
    const Status s = check_walk_plausibility(*clip, c);
    EXPECT_TRUE(s.ok()) << rel << ": " << s.error().to_string();
    ++checked;
  }
  EXPECT_GE(checked, 28);
}

TEST(WalkCheck, EveryBuiltinWalkerPasses) {
  auto set = builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  for (const Walker& w : set->walkers) {
    print(w.id.c_str(), measure_walk(w.loop));
    const Status s = check_walk_plausibility(w.loop, WalkContext{});
    EXPECT_TRUE(s.ok()) << w.id << ": " << s.error().to_string();
  }
}

// A joint map naming every cmu-mb joint, with `swap` ("legs", "arms") exchanged left for right.
std::string cmu_map(const std::string& swap) {
  const std::vector<std::string>& names = testing_bvh::cmu_mb_names();
  const Skeleton& m = mannequin_skeleton();
  std::string json = "{";
  for (int j = 0; j < mannequin_joint::count; ++j) {
    std::string src = names[j];
    const bool leg = j >= mannequin_joint::thigh_l, arm = j >= mannequin_joint::clavicle_l && !leg;
    if ((swap == "legs" && leg) || (swap == "arms" && arm))
      src = src.rfind("Left", 0) == 0 ? "Right" + src.substr(4) : "Left" + src.substr(5);
    json += (j ? ", \"" : "\"") + m.names[j] + "\": \"" + src + "\"";
  }
  return json + "}";
}

// The synthetic walk baked through the manifest path (import, map, retarget, check, loop).
Result<Walker> bake(const Scratch& s, const testing_bvh::SyntheticBvhOptions& o, UpAxis up,
                    const std::string& map_json = "", LengthUnit units = LengthUnit::automatic) {
  ManifestEntry e;
  e.id = "S";
  e.file = "walk.bvh";
  e.path = s.write("walk.bvh", testing_bvh::synthetic_walk_bvh(o));
  e.options.up = up;
  e.options.units = units;
  if (!map_json.empty()) e.joint_map_path = e.joint_map = s.write("map.json", map_json);
  return bake_walker(e);
}

void expect_refused(const Result<Walker>& w, const std::vector<std::string>& needles) {
  ASSERT_FALSE(w.ok()) << "baked, but should be refused";
  const std::string e = w.error().to_string();
  std::printf("refused: %s\n", e.c_str());
  EXPECT_NE(e.find("walk.bvh:frames 0.."), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  for (const std::string& n : needles) EXPECT_NE(e.find(n), std::string::npos) << e << "\n  lacks: " << n;
}

TEST(WalkCheck, SyntheticWalksBakeWithTheRightOptions) {
  Scratch s;
  auto y = bake(s, {}, UpAxis::y);
  ASSERT_TRUE(y.ok()) << y.error().to_string();
  auto z = bake(s, z_up_file(), UpAxis::z);
  ASSERT_TRUE(z.ok()) << z.error().to_string();
  EXPECT_NEAR(z->period, y->period, 1e-6);
  auto mapped = bake(s, {}, UpAxis::y, cmu_map(""));
  ASSERT_TRUE(mapped.ok()) << mapped.error().to_string();
}

TEST(WalkCheck, YUpFileReadAsZUpIsRefusedNamingTheUpAxis) {
  Scratch s;
  expect_refused(bake(s, {}, UpAxis::z), {"above the floor", "the up axis is probably wrong (read as Z up; try up y)"});
}

TEST(WalkCheck, ZUpFileReadAsYUpIsRefusedNamingTheUpAxis) {
  Scratch s;
  expect_refused(bake(s, z_up_file(), UpAxis::y), {"the up axis is probably wrong (read as Y up; try up z)"});
}

TEST(WalkCheck, LegsSwappedLeftRightAreRefused) {
  Scratch s;
  expect_refused(bake(s, {}, UpAxis::y, cmu_map("legs")),
                 {"degrees away from the pelvis's facing", "left and right legs are probably swapped in the joint map"});
}

TEST(WalkCheck, ArmsSwappedLeftRightAreRefused) {
  Scratch s;
  expect_refused(bake(s, {}, UpAxis::y, cmu_map("arms")),
                 {"the chest faces", "left and right arms are probably swapped in the joint map"});
}

TEST(WalkCheck, WrongUnitsAreRefusedNamingTheLikelyOnes) {
  Scratch s;
  // The synthetic file is in centimetres; read as metres its legs are 85 m long.
  expect_refused(bake(s, {}, UpAxis::y, "", LengthUnit::metres),
                 {"the legs are 85", "read in metres, as given", "try units centimetres"});
  // As inches the legs are 2.2 m: still no human's.
  expect_refused(bake(s, {}, UpAxis::y, "", LengthUnit::inches), {"try units centimetres"});
}

// Joint-name detection accepts a rig that lacks only optional joints (item: all-or-nothing detection).
TEST(WalkCheck, RigWithoutToesSecondSpineOrNeckBakesByDetection) {
  Scratch s;
  testing_bvh::SyntheticBvhOptions o;
  o.drop_toes = true;
  o.rename = {{"Spine1", "MidBack"}, {"Neck", "NeckBase"}};
  auto w = bake(s, o, UpAxis::y);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  EXPECT_EQ(nlohmann::json::parse(w->source)["options"]["joint_map"], "cmu-mb");
  auto full = bake(s, {}, UpAxis::y);
  ASSERT_TRUE(full.ok());
  EXPECT_NEAR(w->period, full->period, 0.02);
}

TEST(WalkCheck, KneesBendingBackwardsAreRefused) {
  Scratch s;
  testing_bvh::SyntheticBvhOptions o;
  o.invert_knees = true;
  expect_refused(bake(s, o, UpAxis::y), {"left knee bends backwards", "check which joint the joint map (cmu-mb) takes as calf_l"});
}

}  // namespace
}  // namespace plm
