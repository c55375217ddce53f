// Baking stimulus sets from manifests: manifest validation (one clear error
// per broken input) and the real shared mocap walks baked into loops.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <optional>

#include "stimuli/bake.h"
#include "stimuli/stimulus_set.h"
#include "temp_dir.h"

namespace plm {
namespace {

namespace fs = std::filesystem;

// A scratch folder per test, removed afterwards.
using Scratch = plm_test::TempDir;  // a fresh folder, removed after the test

InputError manifest_error(const Scratch& s, const std::string& text) {
  const std::string path = s.write("m.json", text);
  auto m = load_manifest(path);
  EXPECT_FALSE(m.ok()) << text;
  if (m.ok()) return {};
  EXPECT_EQ(m.error().file, path);
  return m.error();
}

TEST(Manifest, ReadsEntriesAndResolvesPaths) {
  Scratch s;
  const std::string path = s.write("m.json", R"({"name": "lab", "mocap_root": "takes", "walkers": [
    {"id": "A", "label": "male", "file": "a.bvh", "units": "cm", "up": "z", "first_frame": 1, "last_frame": 90},
    {"id": "B", "file": "sub/b.bvh", "units": "auto", "joint_map": "maps/b.json"}]})");
  auto m = load_manifest(path);
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_EQ(m->name, "lab");
  ASSERT_EQ(m->walkers.size(), 2u);
  const ManifestEntry& a = m->walkers[0];
  EXPECT_EQ(a.id, "A");
  EXPECT_EQ(a.label, "male");
  EXPECT_EQ(fs::path(a.path), (s.dir / "takes" / "a.bvh").lexically_normal());
  EXPECT_EQ(a.options.units, LengthUnit::centimetres);
  EXPECT_EQ(a.options.up, UpAxis::z);
  EXPECT_EQ(a.options.first_frame, 1);
  EXPECT_EQ(a.options.last_frame, 90);
  const ManifestEntry& b = m->walkers[1];
  EXPECT_EQ(b.label, "");
  EXPECT_EQ(b.options.units, LengthUnit::automatic);
  EXPECT_EQ(b.options.up, UpAxis::y);
  EXPECT_EQ(fs::path(b.joint_map_path), (s.dir / "takes" / "maps" / "b.json").lexically_normal());
}

TEST(Manifest, NameDefaultsToTheFileStem) {
  Scratch s;
  auto m = load_manifest(s.write("my-lab.json", R"({"walkers": [{"id": "A", "file": "a.bvh"}]})"));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->name, "my-lab");
}

TEST(Manifest, BrokenManifestsGiveOneClearError) {
  Scratch s;
  EXPECT_EQ(manifest_error(s, "{\"walkers\": [").message.rfind("not valid JSON", 0), 0u);
  EXPECT_EQ(manifest_error(s, "[1, 2]").where, "");
  EXPECT_EQ(manifest_error(s, "{}").where, "key walkers");
  EXPECT_EQ(manifest_error(s, R"({"walkers": []})").where, "key walkers");
  EXPECT_EQ(manifest_error(s, R"({"walkers": {"id": "A"}})").where, "key walkers");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"file": "a.bvh"}]})").where, "key walkers[0].id");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A"}]})").where, "key walkers[0].file");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": 7, "file": "a.bvh"}]})").where, "key walkers[0].id");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": 3}]})").where, "key walkers[0].file");
  const InputError units = manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "units": "furlong"}]})");
  EXPECT_EQ(units.where, "key walkers[0].units");
  EXPECT_NE(units.message.find("furlong"), std::string::npos);
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "up": "x"}]})").where, "key walkers[0].up");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "first_frame": -2}]})").where,
            "key walkers[0].first_frame");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "first_frame": 1.5}]})").where,
            "key walkers[0].first_frame");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "first_frame": 9, "last_frame": 3}]})").where,
            "key walkers[0].last_frame");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh", "speed": 3}]})").where, "key walkers[0].speed");
  EXPECT_EQ(manifest_error(s, R"({"walkers": [{"id": "A", "file": "a.bvh"}, {"id": "A", "file": "b.bvh"}]})").where,
            "key walkers[1].id");
  EXPECT_EQ(manifest_error(s, R"({"name": 5, "walkers": [{"id": "A", "file": "a.bvh"}]})").where, "key name");
  EXPECT_EQ(manifest_error(s, R"({"mocap_root": [], "walkers": [{"id": "A", "file": "a.bvh"}]})").where, "key mocap_root");
  auto missing = load_manifest((s.dir / "absent.json").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "no such manifest");
}

TEST(Bake, MissingBvhFileNamesTheManifestEntry) {
  Scratch s;
  auto m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "nowhere.bvh"}]})"));
  ASSERT_TRUE(m.ok());
  auto set = bake_manifest(*m);
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().where, "key walkers[0].file");
  EXPECT_NE(set.error().message.find("nowhere.bvh"), std::string::npos);
}

TEST(Bake, BrokenBvhNamesTheFileAndLine) {
  Scratch s;
  const std::string bvh = s.write("broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition\n");
  auto m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "broken.bvh"}]})"));
  ASSERT_TRUE(m.ok());
  auto set = bake_manifest(*m);
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(fs::path(set.error().file), fs::path(bvh));
  EXPECT_NE(set.error().where.find("line"), std::string::npos) << set.error().to_string();
}

// A well-formed BVH whose joints are no known convention: the error asks for a joint map.
const char* kChainBvh = R"(HIERARCHY
ROOT base
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT link
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0
0 0 0 0 0 0 0 0 0
)";

TEST(Bake, UnknownJointsAskForAJointMap) {
  Scratch s;
  s.write("chain.bvh", kChainBvh);
  auto m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "chain.bvh"}]})"));
  ASSERT_TRUE(m.ok());
  auto set = bake_manifest(*m);
  ASSERT_FALSE(set.ok());
  EXPECT_NE(set.error().file.find("chain.bvh"), std::string::npos) << set.error().to_string();
  EXPECT_NE(set.error().to_string().find("joint map"), std::string::npos) << set.error().to_string();
}

TEST(Bake, MissingJointMapFileNamesTheManifestEntry) {
  Scratch s;
  s.write("chain.bvh", kChainBvh);
  auto m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "chain.bvh", "joint_map": "map.json"}]})"));
  ASSERT_TRUE(m.ok());
  auto set = bake_manifest(*m);
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().where, "key walkers[0].joint_map");
}

// The project's manifest of the shared mocap folder's straight walks.
std::optional<Manifest> shared_walks() {
  auto m = load_manifest(PLM_SOURCE_DIR "/stimuli/manifests/shared-walks.json");
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().to_string());
  if (!m.ok()) return std::nullopt;
  return std::move(*m);
}

TEST(Bake, SharedWalksManifestLoopsEveryWalk) {
  if (!fs::exists(PLM_MOCAP_DIR)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  auto m = shared_walks();
  ASSERT_TRUE(m);
  if (!fs::exists(m->walkers.front().path))
    GTEST_SKIP() << "the manifest's mocap_root does not reach the shared mocap folder from this checkout ("
                 << m->walkers.front().path << ")";
  EXPECT_EQ(m->walkers.size(), 22u);
  auto set = bake_manifest(*m);
  ASSERT_TRUE(set.ok()) << set.error().to_string();
  ASSERT_EQ(set->walkers.size(), m->walkers.size());
  for (const Walker& w : set->walkers) {
    EXPECT_GE(w.period, 0.8) << w.id;
    EXPECT_LE(w.period, 1.6) << w.id;
    EXPECT_LE(w.seam_error, 2.0) << w.id;
    EXPECT_GE(w.loop.frame_count(), 2) << w.id;
    EXPECT_EQ(w.loop.skeleton.joint_count(), set->walkers.front().loop.skeleton.joint_count());
    const nlohmann::json source = nlohmann::json::parse(w.source);
    EXPECT_TRUE(source.contains("file") && source.contains("options")) << w.id;
  }
  EXPECT_EQ(set->find("B1f")->label, "feminine");
  EXPECT_EQ(set->find("B2m")->label, "masculine");
  EXPECT_EQ(set->find("C07a")->label, "unknown");
  EXPECT_EQ(nlohmann::json::parse(set->find("C07a")->source)["file"], "cmu-mb/07_01.bvh");
  EXPECT_EQ(nlohmann::json::parse(set->find("C07a")->source)["options"]["first_frame"], 1);
  // The set saves and loads with the same hash.
  const std::string path = (fs::temp_directory_path() / "plm_bake_shared_walks.json").string();
  ASSERT_TRUE(save_stimulus_set(*set, path).ok());
  auto loaded = load_stimulus_set(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  EXPECT_EQ(loaded->hash, set->hash);
  fs::remove(path);
}

TEST(Bake, HandGivenFrameRangeIsUsed) {
  if (!fs::exists(PLM_MOCAP_DIR)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  ManifestEntry e;
  e.id = "C07a";
  e.file = "cmu-mb/07_01.bvh";
  e.path = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  e.options.units = LengthUnit::cmu;
  e.options.first_frame = 1;
  auto whole = bake_walker(e);
  ASSERT_TRUE(whole.ok()) << whole.error().to_string();
  e.options.first_frame = 40;
  e.options.last_frame = 250;
  auto part = bake_walker(e);
  ASSERT_TRUE(part.ok()) << part.error().to_string();
  EXPECT_EQ(nlohmann::json::parse(part->source)["options"]["first_frame"], 40);
  EXPECT_EQ(nlohmann::json::parse(part->source)["options"]["last_frame"], 250);
  // Same person, same gait: the period hardly changes with the stretch used.
  EXPECT_NEAR(part->period, whole->period, 0.05);
  // Too short a range for one cycle plus the blend window is refused.
  e.options.first_frame = 1;
  e.options.last_frame = 60;
  auto too_short = bake_walker(e);
  ASSERT_FALSE(too_short.ok());
  EXPECT_NE(too_short.error().file.find("07_01.bvh"), std::string::npos) << too_short.error().to_string();
}

TEST(Manifest, PeriodRangeIsReadAndChecked) {
  Scratch s;
  auto m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "a.bvh", "period_range": [0.8, 2.6]}]})"));
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_DOUBLE_EQ(m->walkers[0].period_min_s, 0.8);
  EXPECT_DOUBLE_EQ(m->walkers[0].period_max_s, 2.6);
  m = load_manifest(s.write("m.json", R"({"walkers": [{"id": "A", "file": "a.bvh"}]})"));
  ASSERT_TRUE(m.ok());
  EXPECT_DOUBLE_EQ(m->walkers[0].period_min_s, 0.6);
  EXPECT_DOUBLE_EQ(m->walkers[0].period_max_s, 3.0);
  for (const char* bad : {"[2, 1]", "[0.6]", "\"0.6-3\"", "[0.01, 2]", "[0.6, 1e9]", "[null, 2]"}) {
    const InputError e = manifest_error(s, std::string(R"({"walkers": [{"id": "A", "file": "a.bvh", "period_range": )") + bad + "}]}");
    EXPECT_EQ(e.where, "key walkers[0].period_range") << bad;
    EXPECT_NE(e.message.find("[lo, hi] seconds"), std::string::npos) << e.message;
  }
}

TEST(Bake, EveryRefusedWalkerIsReported) {
  Scratch s;
  s.write("broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition\n");
  s.write("chain.bvh", kChainBvh);
  std::string walkers = R"({"id": "A", "file": "broken.bvh"}, {"id": "B", "file": "nowhere.bvh"}, {"id": "C", "file": "chain.bvh"})";
  const bool real = fs::exists(PLM_MOCAP_DIR "/cmu-mb/07_01.bvh");
  if (real) walkers += R"(, {"id": "D", "file": ")" PLM_MOCAP_DIR R"(/cmu-mb/07_01.bvh", "first_frame": 1})";
  auto m = load_manifest(s.write("m.json", R"({"walkers": [)" + walkers + "]}"));
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  const BakeReport r = bake_manifest_report(*m);
  ASSERT_EQ(r.refused.size(), 3u);
  EXPECT_EQ(r.refused_ids, (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_NE(r.refused[0].file.find("broken.bvh"), std::string::npos);
  EXPECT_EQ(r.refused[1].where, "key walkers[1].file");
  EXPECT_NE(r.refused[2].to_string().find("joint map"), std::string::npos) << r.refused[2].to_string();
  if (real) {
    ASSERT_EQ(r.set.walkers.size(), 1u);
    EXPECT_EQ(r.set.walkers[0].id, "D");
    EXPECT_EQ(r.set.hash, compute_stimulus_set_hash(r.set));
  }
  // bake_manifest still fails, with the first refusal.
  auto set = bake_manifest(*m);
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.error().to_string(), r.refused[0].to_string());
}

// Frames in messages and in the recorded source options are the file's, not counted from first_frame.
TEST(Bake, FrameNumbersAreTheFilesOwn) {
  if (!fs::exists(PLM_MOCAP_DIR)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  ManifestEntry e;
  e.id = "C07a";
  e.file = "cmu-mb/07_01.bvh";
  e.path = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  e.options.first_frame = 100;
  e.options.last_frame = 300;
  auto w = bake_walker(e);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  const nlohmann::json o = nlohmann::json::parse(w->source)["options"];
  const int start = o["loop_start_frame"], a = o["steady_stretch"][0], b = o["steady_stretch"][1];
  EXPECT_GE(a, 100) << o.dump();
  EXPECT_LE(b, 300) << o.dump();
  EXPECT_GE(start, a) << o.dump();
  EXPECT_LE(start + w->period * 120, b + 1) << o.dump();
  EXPECT_EQ(o["period_range"], nlohmann::json({0.6, 3.0}));
  e.options.first_frame = 200;
  e.options.last_frame = 260;
  auto short_walk = bake_walker(e);
  ASSERT_FALSE(short_walk.ok());
  EXPECT_EQ(short_walk.error().where.rfind("frames 2", 0), 0u) << short_walk.error().to_string();
  EXPECT_NE(short_walk.error().where.find("..260"), std::string::npos) << short_walk.error().to_string();
}

TEST(Bake, PeriodRangeReachesTheGaitSearch) {
  if (!fs::exists(PLM_MOCAP_DIR)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  ManifestEntry e;
  e.id = "C07a";
  e.file = "cmu-mb/07_01.bvh";
  e.path = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  e.options.first_frame = 1;
  e.period_min_s = 1.5;  // 07_01's cycle is about 1.08 s
  e.period_max_s = 2.5;
  auto w = bake_walker(e);
  if (w.ok()) {
    EXPECT_GE(w->period, 1.5);  // a double cycle at best, never outside the range
  } else {
    EXPECT_NE(w.error().message.find("gait cycle"), std::string::npos) << w.error().to_string();
  }
  e.period_min_s = 0.8;
  e.period_max_s = 1.4;
  w = bake_walker(e);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  EXPECT_NEAR(w->period, 1.08, 0.1);
  EXPECT_EQ(nlohmann::json::parse(w->source)["options"]["period_range"], nlohmann::json({0.8, 1.4}));
}

}  // namespace
}  // namespace plm
