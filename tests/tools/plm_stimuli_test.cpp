// plm-stimuli from outside: the real binary, its exit codes, its one-line
// errors on stderr and its outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "../stimuli/synthetic_bvh.h"
#include "stimuli/gait_loop.h"
#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/stimulus_set.h"

namespace {

namespace fs = std::filesystem;

const std::string kTool = PLM_BINARY_DIR "/stimuli/plm-stimuli";

struct ToolRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Scratch folder per test.
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() /
          ("plm_stimuli_tool_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name, std::ios::binary) << text;
    return path(name);
  }
  // Runs plm-stimuli with `args` (already shell-quoted), capturing both streams.
  ToolRun run(const std::string& args) const {
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const std::string cmd = "'" + kTool + "' " + args + " >'" + out + "' 2>'" + err + "'";
    const int status = std::system(cmd.c_str());
    ToolRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
};

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Bad input: exit 2 and exactly one line on stderr that contains `needle`.
void expect_one_line_error(const ToolRun& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err << " lacks: " << needle;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

TEST(PlmStimuliTool, HelpAndVersion) {
  Scratch s;
  ASSERT_TRUE(fs::exists(kTool)) << kTool;
  ToolRun help = s.run("--help");
  EXPECT_EQ(help.code, 0);
  for (const char* sub : {"builtin", "info", "bake", "motion-map"}) EXPECT_NE(help.out.find(sub), std::string::npos) << sub;
  ToolRun version = s.run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find("0."), std::string::npos) << version.out;
  ToolRun sub_help = s.run("bake --help");
  EXPECT_EQ(sub_help.code, 0);
  EXPECT_NE(sub_help.out.find("--manifest"), std::string::npos);
}

TEST(PlmStimuliTool, BadUsageExitsTwoWithOneLine) {
  Scratch s;
  expect_one_line_error(s.run(""), "subcommand");
  expect_one_line_error(s.run("frobnicate"), "frobnicate");
  expect_one_line_error(s.run("builtin default21"), "--out");
  expect_one_line_error(s.run("bake --out x.json"), "--manifest");
  expect_one_line_error(s.run("info"), "set");
  expect_one_line_error(s.run("info a b c --bogus"), "bogus");
  // The four tools' convention: the closest name for a typo, NAME VERSION, defaults in --help.
  expect_one_line_error(s.run("bak --manifest m.json"), "unknown command 'bak' (did you mean 'bake'?)");
  expect_one_line_error(s.run("motion-map M1 --stimuli default21 --out m.png --scael shared"),
                        "unknown option '--scael' (did you mean '--scale'?)");
  EXPECT_EQ(s.run("--version").out.rfind("plm-stimuli ", 0), 0u);
  EXPECT_NE(s.run("motion-map --help").out.find("=own"), std::string::npos);
}

TEST(PlmStimuliTool, BuiltinThenInfo) {
  Scratch s;
  const std::string set = s.path("default21.json");
  ToolRun b = s.run("builtin default21 --out " + q(set));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_TRUE(b.err.empty()) << b.err;
  auto loaded = plm::load_stimulus_set(set);
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  const std::string hash = plm::builtin_stimulus_set("default21")->hash;
  EXPECT_EQ(loaded->hash, hash);

  ToolRun info = s.run("info " + q(set));
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("hash: " + hash), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("set: default21"), std::string::npos) << info.out;
  for (const char* col : {"id", "label", "period_s", "frames", "seam_error"}) EXPECT_NE(info.out.find(col), std::string::npos) << col;
  // One table row per walker: the line starts with the id, then the label.
  std::istringstream lines(info.out);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    std::istringstream cols(line);
    std::string id, label;
    double period = 0;
    int frames = 0;
    cols >> id >> label >> period >> frames;
    if (!cols || !loaded->find(id)) continue;
    ++rows;
    EXPECT_EQ(label, loaded->find(id)->label) << line;
    EXPECT_NEAR(period, loaded->find(id)->period, 0.001) << line;
    EXPECT_EQ(frames, loaded->find(id)->loop.frame_count()) << line;
  }
  EXPECT_EQ(rows, 21) << info.out;
  // The built-in name works where a set file is expected.
  ToolRun by_name = s.run("info default21");
  EXPECT_EQ(by_name.code, 0);
  EXPECT_EQ(by_name.out, info.out);
}

TEST(PlmStimuliTool, BadSetsAndNames) {
  Scratch s;
  expect_one_line_error(s.run("builtin default99 --out " + q(s.path("x.json"))), "default99");
  expect_one_line_error(s.run("info " + q(s.path("absent.json"))), "absent.json");
  expect_one_line_error(s.run("info " + q(s.write("bad.json", "{ not json"))), "bad.json");
  expect_one_line_error(s.run("info " + q(s.write("wrong.json", R"({"format": "something-else"})"))), "format");
  // A set whose content no longer matches its hash is refused.
  ASSERT_EQ(s.run("builtin default21 --out " + q(s.path("d.json"))).code, 0);
  std::string text = slurp(s.path("d.json"));
  const size_t at = text.find("\"label\":\"male\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "\"label\":\"mail\"");
  expect_one_line_error(s.run("info " + q(s.write("edited.json", text))), "hash");
  expect_one_line_error(s.run("builtin default21 --out " + q(s.path("no/such/dir/x.json"))), "x.json");
}

TEST(PlmStimuliTool, BadManifestsExitTwoWithOneLine) {
  Scratch s;
  auto bake = [&](const std::string& manifest_text) {
    return s.run("bake --manifest " + q(s.write("m.json", manifest_text)) + " --out " + q(s.path("out.json")));
  };
  expect_one_line_error(bake("{\"walkers\": ["), "m.json:line 1, column 13: not valid JSON");
  expect_one_line_error(bake(R"({"walkers": [{"file": "a.bvh"}]})"), "m.json:key walkers[0].id: missing");
  expect_one_line_error(bake(R"({"walkers": [{"id": ["A"], "file": "a.bvh"}]})"), "m.json:key walkers[0].id");
  expect_one_line_error(bake(R"({"walkers": [{"id": "A", "file": "a.bvh", "units": "feet"}]})"),
                        "m.json:key walkers[0].units: unknown units 'feet'");
  expect_one_line_error(bake(R"({"walkers": [{"id": "A", "file": "a.bvh"}]})"), "m.json:key walkers[0].file: no such BVH file");
  s.write("broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition\n}\nMOTION\nFrames: 1\n");
  expect_one_line_error(bake(R"({"walkers": [{"id": "A", "file": "broken.bvh"}]})"), "broken.bvh:line");
  s.write("chain.bvh",
          "HIERARCHY\nROOT base\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
          "  JOINT link\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
          "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n"
          "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n");
  expect_one_line_error(bake(R"({"walkers": [{"id": "A", "file": "chain.bvh"}]})"), "chain.bvh");
  s.write("map.json", R"({"pelvis": "no_such_joint"})");
  expect_one_line_error(bake(R"({"walkers": [{"id": "A", "file": "chain.bvh", "joint_map": "map.json"}]})"), "map.json");
  expect_one_line_error(s.run("bake --manifest " + q(s.path("absent.json")) + " --out " + q(s.path("o.json"))),
                        "absent.json: no such manifest");
  EXPECT_FALSE(fs::exists(s.path("out.json")));
}

TEST(PlmStimuliTool, MotionMapOfBuiltinWalkers) {
  Scratch s;
  const std::string png = s.path("m1.png");
  ToolRun self = s.run("motion-map M1 --stimuli default21 --out " + q(png));
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_NE(self.out.find("period"), std::string::npos) << self.out;
  ASSERT_TRUE(fs::exists(png));
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
  ToolRun pair = s.run("motion-map M1 F2 --stimuli default21 --out " + q(s.path("m1f2.png")));
  ASSERT_EQ(pair.code, 0) << pair.err;
  EXPECT_NE(pair.out.find("blending line"), std::string::npos) << pair.out;
  expect_one_line_error(s.run("motion-map M99 --stimuli default21 --out " + q(s.path("x.png"))), "M99");
  expect_one_line_error(s.run("motion-map M1 --out " + q(s.path("x.png"))), "M1");
  expect_one_line_error(s.run("motion-map " + q(s.write("junk.bvh", "not a bvh\n")) + " --out " + q(s.path("x.png"))),
                        "junk.bvh");
}

TEST(PlmStimuliTool, MotionMapOfARealWalk) {
  const std::string bvh = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  Scratch s;
  ToolRun r = s.run("motion-map " + q(bvh) + " --out " + q(s.path("0701.png")));
  ASSERT_EQ(r.code, 0) << r.err;
  // CMU 07_01 walks with a gait cycle of about 1.08 s.
  const size_t at = r.out.find('(');
  ASSERT_NE(at, std::string::npos) << r.out;
  const double period = std::stod(r.out.substr(at + 1));
  EXPECT_GT(period, 0.95) << r.out;
  EXPECT_LT(period, 1.25) << r.out;
}

TEST(PlmStimuliTool, BakesTheSharedWalksManifest) {
  const std::string manifest = PLM_SOURCE_DIR "/stimuli/manifests/shared-walks.json";
  if (!fs::exists(PLM_MOCAP_DIR "/cmu-mb/07_01.bvh")) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  if (!fs::exists(PLM_SOURCE_DIR "/../shared/data/mocap/cmu-mb/07_01.bvh"))
    GTEST_SKIP() << "the manifest's mocap_root (../../../shared/data/mocap) is not beside this checkout";
  Scratch s;
  const std::string out = s.path("walks.json");
  ToolRun r = s.run("bake --manifest " + q(manifest) + " --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  auto set = plm::load_stimulus_set(out);
  ASSERT_TRUE(set.ok()) << set.error().to_string();
  EXPECT_EQ(set->walkers.size(), 22u);
  ToolRun info = s.run("info " + q(out));
  ASSERT_EQ(info.code, 0);
  EXPECT_NE(info.out.find("hash: " + set->hash), std::string::npos);
  for (const char* id : {"C02a", "C07a", "C12b", "B1n", "B1f", "B2m"}) EXPECT_NE(info.out.find(id), std::string::npos) << id;
}

// A tiny Frame Time once crashed bake and motion-map with SIGSEGV.
TEST(PlmStimuliTool, TinyFrameTimeIsRefusedByBakeAndMotionMap) {
  const std::string bvh = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  Scratch s;
  std::string text = slurp(bvh);
  const size_t at = text.find("Frame Time:");
  ASSERT_NE(at, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  text.replace(at, text.find('\n', at) - at, "Frame Time: 1e-9");
  const std::string tiny = s.write("tiny.bvh", text);
  const std::string where = "tiny.bvh:line " + std::to_string(line) + ": Frame Time '1e-9' s is";
  expect_one_line_error(s.run("motion-map " + q(tiny) + " --out " + q(s.path("x.png"))), where);
  s.write("m.json", R"({"walkers": [{"id": "A", "file": "tiny.bvh", "first_frame": 1}]})");
  expect_one_line_error(s.run("bake --manifest " + q(s.path("m.json")) + " --out " + q(s.path("o.json"))), where);
  EXPECT_FALSE(fs::exists(s.path("o.json")));
}

// Every refused walker gets its line; --keep-going writes the rest and lists the skipped ones.
TEST(PlmStimuliTool, BakeReportsEveryRefusedWalkerAndKeepsGoingOnRequest) {
  const std::string bvh = PLM_MOCAP_DIR "/cmu-mb/07_01.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << "shared mocap folder " PLM_MOCAP_DIR " is absent";
  Scratch s;
  s.write("broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition\n");
  const std::string m = s.write("m.json", R"({"walkers": [{"id": "A", "file": "broken.bvh"}, {"id": "G", "file": ")" + bvh +
                                              R"(", "first_frame": 1}, {"id": "B", "file": "nowhere.bvh"}]})");
  const std::string out = s.path("o.json");
  ToolRun r = s.run("bake --manifest " + q(m) + " --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 2) << r.err;
  EXPECT_NE(r.err.find("broken.bvh:line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("m.json:key walkers[2].file: no such BVH file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = s.run("bake --keep-going --manifest " + q(m) + " --out " + q(out));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(line_count(r.err), 2) << r.err;
  EXPECT_NE(r.err.find("(walker 'A' skipped)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(walker 'B' skipped)"), std::string::npos) << r.err;
  auto set = plm::load_stimulus_set(out);
  ASSERT_TRUE(set.ok()) << set.error().to_string();
  ASSERT_EQ(set->walkers.size(), 1u);
  EXPECT_EQ(set->walkers[0].id, "G");
  // Nothing baked: no file even with --keep-going.
  const std::string none = s.write("none.json", R"({"walkers": [{"id": "A", "file": "broken.bvh"}]})");
  r = s.run("bake --keep-going --manifest " + q(none) + " --out " + q(s.path("none_out.json")));
  expect_one_line_error(r, "broken.bvh:line");
  EXPECT_FALSE(fs::exists(s.path("none_out.json")));
}

}  // namespace

namespace {

// ---- Motion input hardening: implausible takes, motion-map import options, non-regular files,
// glitches inside loops ------------------------------------------------------------------------

// The synthetic walk's joint names with a prefix no convention knows, and the map that names them.
plm::testing_bvh::SyntheticBvhOptions odd_names(bool z_up) {
  plm::testing_bvh::SyntheticBvhOptions o;
  o.z_up = z_up;
  for (const std::string& n : plm::testing_bvh::cmu_mb_names()) o.rename[n] = "bone_" + n;
  return o;
}

std::string odd_names_map(bool swap_legs = false) {
  const auto& names = plm::testing_bvh::cmu_mb_names();
  const auto& m = plm::mannequin_skeleton().names;
  std::string json = "{";
  for (size_t j = 0; j < names.size(); ++j) {
    std::string src = names[j];
    if (swap_legs && j >= plm::mannequin_joint::thigh_l)
      src = src.rfind("Left", 0) == 0 ? "Right" + src.substr(4) : "Left" + src.substr(5);
    json += (j ? ", \"" : "\"") + m[j] + "\": \"bone_" + src + "\"";
  }
  return json + "}";
}

TEST(PlmStimuliTool, BakeRefusesAWrongUpAxisAndSwappedLegs) {
  Scratch s;
  s.write("walk.bvh", plm::testing_bvh::synthetic_walk_bvh());
  s.write("odd.bvh", plm::testing_bvh::synthetic_walk_bvh(odd_names(false)));
  s.write("swap.json", odd_names_map(true));
  s.write("good.json", odd_names_map(false));
  const std::string out = s.path("o.json");
  s.write("z.json", R"({"walkers": [{"id": "A", "file": "walk.bvh", "up": "z"}]})");
  ToolRun z = s.run("bake --manifest " + q(s.path("z.json")) + " --out " + q(out));
  std::printf("Y-up file baked with up z: %s", z.err.c_str());
  expect_one_line_error(z, "walk.bvh:frames 0..259: the pelvis is 0.20 m above the floor");
  expect_one_line_error(z, "the up axis is probably wrong (read as Z up; try up y)");
  s.write("swap_m.json", R"({"walkers": [{"id": "A", "file": "odd.bvh", "joint_map": "swap.json"}]})");
  ToolRun sw = s.run("bake --manifest " + q(s.path("swap_m.json")) + " --out " + q(out));
  std::printf("legs swapped in the joint map: %s", sw.err.c_str());
  expect_one_line_error(sw, "left and right legs are probably swapped in the joint map");
  EXPECT_FALSE(fs::exists(out));
  // The same files with the right options bake.
  s.write("ok.json", R"({"walkers": [{"id": "A", "file": "walk.bvh"}, {"id": "B", "file": "odd.bvh", "joint_map": "good.json"}]})");
  ToolRun ok = s.run("bake --manifest " + q(s.path("ok.json")) + " --out " + q(out));
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(PlmStimuliTool, MotionMapTakesTheManifestImportOptions) {
  Scratch s;
  const std::string bvh = s.write("odd_z.bvh", plm::testing_bvh::synthetic_walk_bvh(odd_names(true)));
  const std::string map = s.write("map.json", odd_names_map());
  const std::string png = s.path("m.png");
  // Without the options the take cannot be opened: no convention, and then the wrong up axis.
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --out " + q(png)), "give a JSON joint map");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --joint-map " + q(map) + " --out " + q(png)),
                        "try up z");
  ToolRun r = s.run("motion-map " + q(bvh) + " --joint-map " + q(map) + " --up z --units cm --first-frame 10 "
                    "--last-frame 209 --period-range 0.8 1.5 --out " + q(png));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("200x200 frames, period"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(png));
  // Bad option values: one line naming the option.
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --units furlong --out " + q(png)), "--units: unknown units 'furlong'");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --up x --out " + q(png)), "--up: expected y or z");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --first-frame 9 --last-frame 3 --out " + q(png)),
                        "--last-frame: is before --first-frame");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --period-range 3 1 --out " + q(png)), "--period-range");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --joint-map " + q(s.path("none.json")) + " --out " + q(png)),
                        "none.json: no such joint map file");
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --first-frame 5000 --out " + q(png)), "first frame 5000");
}

TEST(PlmStimuliTool, NonRegularInputsExitTwoWithTheirOwnMessage) {
  Scratch s;
  fs::create_directories(s.dir / "takes.bvh");
  fs::create_symlink("loop_b.bvh", s.dir / "loop_a.bvh");
  fs::create_symlink("loop_a.bvh", s.dir / "loop_b.bvh");
  ASSERT_EQ(std::system(("mkfifo '" + s.path("pipe.bvh") + "'").c_str()), 0);
  const std::pair<const char*, const char*> cases[] = {
      {"takes.bvh", "a directory, expected a BVH file"},
      {"loop_a.bvh", "symbolic-link loop"},
      {"pipe.bvh", "a FIFO (named pipe), expected a BVH file"},
  };
  for (auto [name, message] : cases) {
    ToolRun m = s.run("motion-map " + q(s.path(name)) + " --out " + q(s.path("x.png")));
    expect_one_line_error(m, std::string(name) + ": " + message);
    s.write("m.json", std::string(R"({"walkers": [{"id": "A", "file": ")") + name + "\"}]}");
    ToolRun b = s.run("bake --manifest " + q(s.path("m.json")) + " --out " + q(s.path("o.json")));
    expect_one_line_error(b, std::string("m.json:key walkers[0].file: '") );
    EXPECT_NE(b.err.find(message), std::string::npos) << b.err;
    EXPECT_EQ(b.err.find("internal error"), std::string::npos) << b.err;
  }
  expect_one_line_error(s.run("motion-map /dev/null --out " + q(s.path("x.png"))),
                        "/dev/null: a character device, expected a BVH file");
}

// A take too long to draw as a map (frames²) is refused with a hint, not std::bad_alloc.
TEST(PlmStimuliTool, MotionMapOfAVeryLongTakeAsksForAFrameRange) {
  Scratch s;
  plm::testing_bvh::SyntheticBvhOptions o;
  o.cycles = 90;  // 5850 frames at 60 Hz
  const std::string bvh = s.write("long.bvh", plm::testing_bvh::synthetic_walk_bvh(o));
  expect_one_line_error(s.run("motion-map " + q(bvh) + " --out " + q(s.path("x.png"))),
                        "long.bvh: take has 5850 frames; a motion map draws at most 5000 (choose a stretch with "
                        "--first-frame and --last-frame)");
  ToolRun r = s.run("motion-map " + q(bvh) + " --last-frame 599 --out " + q(s.path("x.png")));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(PlmStimuliTool, InfoWarnsAboutAGlitchInsideALoop) {
  Scratch s;
  auto set = plm::builtin_stimulus_set("default21");
  ASSERT_TRUE(set.ok());
  ToolRun clean = s.run("info default21");
  ASSERT_EQ(clean.code, 0);
  EXPECT_TRUE(clean.err.empty()) << clean.err;
  EXPECT_NE(clean.out.find("max_jump"), std::string::npos) << clean.out;
  // A one-frame jerk of 5 cm inside M3's loop: the seam stays as it was.
  plm::Walker& m3 = set->walkers[2];
  ASSERT_EQ(m3.id, "M3");
  m3.loop.frames[50].root_translation.x() += 0.05;
  set->hash = plm::compute_stimulus_set_hash(*set);
  const std::string path = s.path("glitch.json");
  ASSERT_TRUE(plm::save_stimulus_set(*set, path).ok());
  ToolRun r = s.run("info " + q(path));
  EXPECT_EQ(r.code, 0) << r.err;
  std::printf("%s", r.err.c_str());
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("glitch.json:walker M3: warning: the largest frame-to-frame jump, loop frame 49 to 50"),
            std::string::npos) << r.err;
  // The table shows the ratio and where it is.
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind("M3 ", 0) == 0) {
      std::istringstream cols(line);
      std::string id, label;
      double period, fps, seam, jump;
      int frames, at;
      cols >> id >> label >> period >> frames >> fps >> seam >> jump >> at;
      EXPECT_GT(jump, plm::kJumpWarning) << line;
      EXPECT_TRUE(at == 49 || at == 50) << line;
      EXPECT_LT(seam, 1.0) << line;
    }
}

}  // namespace
