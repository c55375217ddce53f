// Joint-name maps: built-in conventions on the real files, Mixamo names, and
// a lab's JSON map with errors naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "stimuli/bvh_import.h"
#include "stimuli/joint_map.h"

namespace {

using namespace plm;

Skeleton named(const std::vector<std::string>& names) {
  Skeleton s;
  s.names = names;
  for (size_t j = 0; j < names.size(); ++j) {
    s.parents.push_back(static_cast<int>(j) - 1);
    s.offsets.push_back(Vec3(0, j ? 0.1 : 0, 0));
    s.end_offsets.push_back(Vec3::Zero());
  }
  return s;
}

TEST(JointMap, DetectsEachConventionOfTheSharedFiles) {
  const std::filesystem::path dir = PLM_MOCAP_DIR;
  if (!std::filesystem::exists(dir / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << dir;
  const std::pair<const char*, const char*> cases[] = {
      {"cmu-mb/07_01.bvh", "cmu-mb"},        {"cmu-daz/10_04.bvh", "cmu-daz"},
      {"misc/cmu-daz_07_01.bvh", "cmu-daz"}, {"cmu-max/131_01.bvh", "cmu-max"},
      {"misc/bvh11_scaled_131_01.bvh", "cmu-max"}, {"bandai/dataset-2_walk_normal_001.bvh", "bandai"},
  };
  for (auto [file, convention] : cases) {
    auto r = import_bvh((dir / file).string());
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    auto m = detect_joint_map(r->clip.skeleton, file);
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    EXPECT_EQ(m->convention, convention) << file;
    const Skeleton& s = r->clip.skeleton;
    // Spot checks of what maps to what.
    using namespace mannequin_joint;
    const std::string thigh = s.names[m->source[thigh_l]], forearm = s.names[m->source[forearm_r]];
    if (m->convention == "cmu-mb") { EXPECT_EQ(thigh + "/" + forearm, "LeftUpLeg/RightForeArm"); }
    if (m->convention == "cmu-daz") { EXPECT_EQ(thigh + "/" + forearm, "lThigh/rForeArm"); }
    if (m->convention == "cmu-max") { EXPECT_EQ(thigh + "/" + forearm, "LeftHip/RightElbow"); }
    if (m->convention == "bandai") { EXPECT_EQ(thigh + "/" + forearm, "UpperLeg_L/LowerArm_R"); }
    if (m->convention == "cmu-daz") { EXPECT_EQ(m->source[toe_l], -1); }
  }
}

TEST(JointMap, DetectsMixamoNames) {
  std::vector<std::string> names;
  for (const char* n : {"Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm",
                        "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg",
                        "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"})
    names.push_back(std::string("mixamorig:") + n);
  auto m = detect_joint_map(named(names), "x.bvh");
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->convention, "mixamo");
  EXPECT_EQ(m->source[mannequin_joint::chest], 3);  // Spine2 carries the shoulders
  EXPECT_EQ(m->source[mannequin_joint::toe_r], 21);
}

TEST(JointMap, UnknownNamesGiveAnErrorNamingTheFile) {
  auto m = detect_joint_map(named({"root", "a", "b"}), "odd.bvh");
  ASSERT_FALSE(m.ok());
  const std::string e = m.error().to_string();
  EXPECT_EQ(e.rfind("odd.bvh: joint names (root, a, b) match no built-in convention", 0), 0u) << e;
  EXPECT_NE(e.find("JSON joint map"), std::string::npos) << e;
}

// The cmu-mb names, optionally without some of them.
std::vector<std::string> cmu_mb_without(const std::vector<std::string>& absent) {
  std::vector<std::string> names;
  for (const char* n : {"Hips", "Spine", "Spine1", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
                        "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot",
                        "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"})
    if (std::find(absent.begin(), absent.end(), n) == absent.end()) names.push_back(n);
  return names;
}

// Detection was all-or-nothing: a rig without toes, a second spine joint or a neck needed a full map.
TEST(JointMap, OptionalJointsMayBeAbsent) {
  using namespace mannequin_joint;
  const Skeleton s = named(cmu_mb_without({"LeftToeBase", "RightToeBase", "Spine1", "Neck", "LeftShoulder"}));
  auto m = detect_joint_map(s, "rig.bvh");
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->convention, "cmu-mb");
  for (int j : {toe_l, toe_r, chest, neck, clavicle_l}) EXPECT_EQ(m->source[j], -1) << j;
  EXPECT_EQ(s.names[m->source[thigh_l]], "LeftUpLeg");
  EXPECT_EQ(s.names[m->source[clavicle_r]], "RightShoulder");
  EXPECT_EQ(s.names[m->source[head]], "Head");
  // An essential joint (a hand, a leg) still has to be there, and the message names it.
  auto no_hand = detect_joint_map(named(cmu_mb_without({"LeftHand", "LeftToeBase"})), "rig.bvh");
  ASSERT_FALSE(no_hand.ok());
  EXPECT_NE(no_hand.error().message.find("closest is cmu-mb (missing LeftHand)"), std::string::npos)
      << no_hand.error().to_string();
}

// A full match wins over a partial one of another convention.
TEST(JointMap, TheConventionFindingMostJointsWins) {
  std::vector<std::string> names = cmu_mb_without({});
  auto m = detect_joint_map(named(names), "rig.bvh");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->convention, "cmu-mb");
  for (int j = 0; j < mannequin_joint::count; ++j) EXPECT_GE(m->source[j], 0) << j;
}

// Names from the file are quoted with control bytes and invalid UTF-8 escaped, as the BVH importer does.
TEST(JointMap, MessagesEscapeNonPrintableBytes) {
  auto d = detect_joint_map(named({"ro\x01ot", "a\xff", "b"}), "odd.bvh");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("joint names (ro\\x01ot, a\\xff, b)"), std::string::npos) << d.error().message;
  const Skeleton s = named({"R", "LT", "LK", "LA", "RT", "RK", "RA"});
  auto k = parse_joint_map("{\"pel\\u001bvis\": \"R\"}", "lab.json", s);
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().where, "key pel\\x1bvis");
  auto v = parse_joint_map("{\"pelvis\": \"Hi\\u0007ps\"}", "lab.json", s);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message, "source joint 'Hi\\x07ps' is not in the skeleton");
}

TEST(JointMap, JsonMapAndItsErrors) {
  const Skeleton s = named({"R", "LT", "LK", "LA", "RT", "RK", "RA"});
  const std::string good = R"({"pelvis":"R","thigh_l":"LT","calf_l":"LK","foot_l":"LA","thigh_r":"RT","calf_r":"RK","foot_r":"RA","toe_l":null})";
  auto m = parse_joint_map(good, "lab.json", s);
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->convention, "custom");
  EXPECT_EQ(m->source[mannequin_joint::calf_r], 5);
  EXPECT_EQ(m->source[mannequin_joint::head], -1);

  auto err = [&](const std::string& json) { return parse_joint_map(json, "lab.json", s).error().to_string(); };
  EXPECT_EQ(err(R"({"pelvis":"R","knee_l":"LK"})"),
            "lab.json:key knee_l: unknown mannequin joint (expected pelvis, spine, ..., toe_r)");
  EXPECT_EQ(err(R"({"pelvis":"Hips"})"), "lab.json:key pelvis: source joint 'Hips' is not in the skeleton");
  EXPECT_EQ(err(R"({"pelvis":3})"), "lab.json:key pelvis: value must be a source joint name");
  EXPECT_EQ(err(R"({"pelvis":"R"})"), "lab.json:key thigh_l: missing (the root and both legs are required)");
  EXPECT_EQ(err("[1,2]").rfind("lab.json: a joint map must be a JSON object", 0), 0u);
  EXPECT_EQ(err("{\"pelvis\": ").rfind("lab.json:line 1, column ", 0), 0u) << err("{\"pelvis\": ");

  // From a file; a missing file names itself.
  const auto path = std::filesystem::temp_directory_path() / "plm_joint_map_test.json";
  std::ofstream(path) << good;
  auto f = load_joint_map(path.string(), s);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  EXPECT_EQ(f->source[mannequin_joint::foot_l], 3);
  std::filesystem::remove(path);
  EXPECT_EQ(load_joint_map("no/such.json", s).error().to_string(), "no/such.json: no such joint map file");
}

}  // namespace
