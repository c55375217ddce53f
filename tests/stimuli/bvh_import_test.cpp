// BVH import: the shared real files against their manifest, hand-computed FK
// of a tiny file, options (frame range, units, Z up) and every malformed case
// giving "<file>:line N: problem".
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "matchers.h"
#include "stimuli/bvh_import.h"
#include "stimuli/forward_kinematics.h"

namespace {

using plm::BvhImportOptions;
using plm::LengthUnit;
using plm::parse_bvh;
using plm::Vec3;

// Splits one CSV line with quoted fields ("a,b" and "" escapes).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') out.emplace_back();
    else if (c != '\r') out.back() += c;
  }
  return out;
}

TEST(BvhImport, EveryManifestFileLoadsWithItsFramesJointsAndRate) {
  const std::filesystem::path dir = PLM_MOCAP_DIR;
  if (!std::filesystem::exists(dir / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << dir;
  std::ifstream in(dir / "MANIFEST.csv");
  std::string line;
  std::getline(in, line);
  const auto header = split_csv(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  ASSERT_TRUE(col.count("path") && col.count("frames") && col.count("joints") && col.count("frame_rate_hz"));
  int files = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto row = split_csv(line);
    const std::string path = (dir / row[col["path"]]).string();
    SCOPED_TRACE(path);
    auto r = plm::import_bvh(path);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->frames_in_file, std::stoi(row[col["frames"]]));
    EXPECT_EQ(r->clip.frame_count(), std::stoi(row[col["frames"]]));
    EXPECT_EQ(r->clip.skeleton.joint_count(), std::stoi(row[col["joints"]]));
    EXPECT_NEAR(r->clip.frame_rate, std::stod(row[col["frame_rate_hz"]]), 0.01);
    EXPECT_EQ(r->clip.skeleton.validate(), "");
    // Every real file is a person (or fairmotion's 13-unit chain): in metres
    // after conversion the body is between 0.3 and 2.5 m across.
    const auto g = plm::forward_kinematics(r->clip.skeleton, r->clip.frames[r->clip.frame_count() / 2]);
    double lo = 1e9, hi = -1e9;
    for (const Vec3& p : g.positions) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
    EXPECT_GT(hi - lo, 0.3);
    EXPECT_LT(hi - lo, 2.5);
    ++files;
  }
  EXPECT_EQ(files, 30);
}

TEST(BvhImport, UnitsAreDetectedPerConvention) {
  const std::filesystem::path dir = PLM_MOCAP_DIR;
  if (!std::filesystem::exists(dir / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << dir;
  const std::pair<const char*, LengthUnit> cases[] = {
      {"cmu-mb/07_01.bvh", LengthUnit::cmu},
      {"cmu-max/131_01.bvh", LengthUnit::cmu},
      {"misc/bvh11_scaled_131_01.bvh", LengthUnit::metres},
      {"misc/cmu-daz_07_01.bvh", LengthUnit::centimetres},
      {"bandai/dataset-1_walk_normal_001.bvh", LengthUnit::centimetres},
  };
  for (auto [file, unit] : cases) {
    auto r = plm::import_bvh((dir / file).string());
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->unit_used, unit) << file;
  }
  // The CMU-unit file and the bvh11 metre copy give the same skeleton.
  auto a = plm::import_bvh((dir / "cmu-max/131_01.bvh").string());
  auto b = plm::import_bvh((dir / "misc/bvh11_scaled_131_01.bvh").string());
  ASSERT_TRUE(a.ok() && b.ok());
  for (int j = 0; j < a->clip.skeleton.joint_count(); ++j)
    EXPECT_VEC3_NEAR(a->clip.skeleton.offsets[j], b->clip.skeleton.offsets[j], 2e-3);
}

TEST(BvhImport, BandaiHipsTrajectoryIsCarriedByTheRoot) {
  const std::filesystem::path dir = PLM_MOCAP_DIR;
  if (!std::filesystem::exists(dir / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << dir;
  auto r = plm::import_bvh((dir / "bandai/dataset-2_walk_normal_001.bvh").string());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  // Frame 0 of that file puts Hips at (1.12056, 93.1488, -543.347) cm.
  const auto g = plm::forward_kinematics(r->clip.skeleton, r->clip.frames[0]);
  const int hips = *r->clip.skeleton.find("Hips");
  EXPECT_VEC3_NEAR(g.positions[hips], Vec3(0.0112056, 0.931488, -5.43347), 1e-6);
  // A walk of several metres along Z.
  const auto g2 = plm::forward_kinematics(r->clip.skeleton, r->clip.frames.back());
  EXPECT_GT(std::abs(g2.positions[hips].z() - g.positions[hips].z()), 5.0);
}

// Two joints and an End Site; root in ZXY, child in XYZ (see the expected
// positions worked out below).
const char* kTiny =
    "HIERARCHY\r\n"
    "ROOT root\n"
    "{\n"
    "\tOFFSET 0 0 0\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation \n"
    "  JOINT a\n"
    "  {\n"
    "OFFSET 0 10 0\n"
    "    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    JOINT b\n"
    "    {\n"
    "      OFFSET 0 5 0\n"
    "      CHANNELS 3 Zrotation Yrotation Xrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 0 1\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames:\t2\n"
    "Frame Time: .0083333\r\n"
    "1 2 3 90 90 0 90 90 0 0 0 0\n"
    "+1.0e0 2 3 -0 0.0 0 90 90 0 0 0 0   \r\n";

TEST(BvhImport, TinyFileMatchesHandComputedKinematics) {
  BvhImportOptions o;
  o.units = LengthUnit::metres;
  auto r = parse_bvh(kTiny, "tiny.bvh", o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const plm::Clip& c = r->clip;
  ASSERT_EQ(c.skeleton.joint_count(), 3);
  ASSERT_EQ(c.frame_count(), 2);
  EXPECT_NEAR(c.frame_rate, 1.0 / 0.0083333, 1e-9);
  EXPECT_VEC3_NEAR(c.skeleton.end_offsets[2], Vec3(0, 0, 1), 1e-12);
  // Frame 0. Root ZXY (Z=90, X=90): R0 = Rz90·Rx90. a = (1,2,3) + R0·(0,10,0):
  // Rx90 takes (0,10,0) to (0,0,10), Rz90 keeps it: a = (1,2,13).
  // a is XYZ (X=90, Y=90): Ra = Rx90·Ry90. b = a + R0·Ra·(0,5,0): Ry90 keeps
  // (0,5,0), Rx90 -> (0,0,5), Rx90 -> (0,-5,0), Rz90 -> (5,0,0): b = (6,2,13).
  auto g = plm::forward_kinematics(c.skeleton, c.frames[0]);
  EXPECT_VEC3_NEAR(g.positions[0], Vec3(1, 2, 3), 1e-12);
  EXPECT_VEC3_NEAR(g.positions[1], Vec3(1, 2, 13), 1e-12);
  EXPECT_VEC3_NEAR(g.positions[2], Vec3(6, 2, 13), 1e-12);
  // Frame 1: root unrotated. a = (1,12,3); b = a + Rx90·Ry90·(0,5,0) = a + (0,0,5).
  g = plm::forward_kinematics(c.skeleton, c.frames[1]);
  EXPECT_VEC3_NEAR(g.positions[1], Vec3(1, 12, 3), 1e-12);
  EXPECT_VEC3_NEAR(g.positions[2], Vec3(1, 12, 8), 1e-12);
}

TEST(BvhImport, FrameRangeUnitsAndZUp) {
  BvhImportOptions o;
  o.units = LengthUnit::centimetres;
  o.first_frame = 1;
  auto r = parse_bvh(kTiny, "tiny.bvh", o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->clip.frame_count(), 1);
  EXPECT_EQ(r->frames_in_file, 2);
  EXPECT_DOUBLE_EQ(r->detected_scale, 0.01);
  auto g = plm::forward_kinematics(r->clip.skeleton, r->clip.frames[0]);
  EXPECT_VEC3_NEAR(g.positions[2], Vec3(0.01, 0.12, 0.08), 1e-12);
  // Z up: (x, y, z) in the file is (x, z, -y) with Y up.
  o.up = plm::UpAxis::z;
  r = parse_bvh(kTiny, "tiny.bvh", o);
  ASSERT_TRUE(r.ok());
  g = plm::forward_kinematics(r->clip.skeleton, r->clip.frames[0]);
  EXPECT_VEC3_NEAR(g.positions[2], Vec3(0.01, 0.08, -0.12), 1e-12);
  o.up = plm::UpAxis::y;
  o.first_frame = 0;
  o.last_frame = 0;
  r = parse_bvh(kTiny, "tiny.bvh", o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->clip.frame_count(), 1);
  o.first_frame = 2;
  o.last_frame = -1;
  r = parse_bvh(kTiny, "tiny.bvh", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find("first frame 2"), std::string::npos) << r.error().to_string();
}

std::string header(const std::string& motion) {
  return "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
         " JOINT j\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n" + motion;  // MOTION starts on line 16
}

struct Bad {
  std::string text;
  int line;
  std::string problem;
};

TEST(BvhImport, MalformedFilesNameFileLineAndProblem) {
  const std::string ok_motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 0 0 0 0\n";
  ASSERT_TRUE(parse_bvh(header(ok_motion), "x.bvh").ok());
  const Bad cases[] = {
      {header("MOTION\nFrames: 3\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 0 0 0 0\n"), 21, "truncated MOTION"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 0 0 0\n"), 20, "has 5 values, expected 6"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 7\n0 0 0 0 0 0\n"), 19, "more than 6 values"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 abc 0 0 0\n"), 20, "'abc' is not a number"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 nan 0 0 0\n"), 20, "'nan' is not finite"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 inf 0 0\n0 0 0 0 0 0\n"), 19, "not finite"},
      {header("MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 1e999 0 0\n0 0 0 0 0 0\n"), 19, "not finite"},
      {header("MOTION\nFrames: 0\nFrame Time: 0.01\n"), 17, "zero frames"},
      {header("MOTION\nFrames: 99999999999\nFrame Time: 0.01\n0 0 0 0 0 0\n"), 17, "too large"},
      {header("MOTION\nFrames: 50000\nFrame Time: 0.01\n0 0 0 0 0 0\n"), 17, "more than the file holds"},
      {header("MOTION\nFrames: -4\nFrame Time: 0.01\n"), 17, "negative frame count"},
      {header("MOTION\nFrames: two\nFrame Time: 0.01\n"), 17, "'two' is not a whole number"},
      {header("MOTION\nFrames: 1\nFrame Time: 0\n0 0 0 0 0 0\n"), 18, "Frame Time must be positive"},
      {header("MOTION\nFrames: 1\nFrame Time: x\n0 0 0 0 0 0\n"), 18, "not a number"},
      {header("MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 0 0 0 0\n"), 20, "more frame lines"},
      {header("MOTION\n"), 17, "expected 'Frames:'"},
      {header(""), 16, "expected MOTION, found end of file"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT j\n {\n"
       "  OFFSET 0 1 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n",
       10, "MOTION before the hierarchy is closed"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n}\nMOTION\n", 7,
       "unbalanced '}'"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n", 6,
       "unexpected end of file in HIERARCHY"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 zero 0\n}\n", 4, "OFFSET value 'zero' is not a number"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 0\n}\n", 4, "OFFSET needs 3 numbers"},
      {"HIERARCHY\nROOT r\n{\n CHANNELS 3 Xposition Wrotation Zposition\n}\n", 4, "unknown channel 'Wrotation'"},
      {"HIERARCHY\nROOT r\n{\n CHANNELS 9 Xposition\n}\n", 4, "CHANNELS count '9'"},
      {"HIERARCHY\nROOT r\n{\n JOINT r\n {\n }\n}\n", 4, "duplicate joint name 'r'"},
      {"HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n", 6, "no channels"},
      {"HIERARCHY\nROOT r\n{\n bogus\n}\n", 4, "unexpected 'bogus'"},
      {"\n\nhello\n", 3, "expected HIERARCHY, found 'hello'"},
      {"", 1, "expected HIERARCHY, found end of file"},
  };
  for (const Bad& b : cases) {
    auto r = parse_bvh(b.text, "bad.bvh");
    ASSERT_FALSE(r.ok()) << b.problem;
    const std::string msg = r.error().to_string();
    EXPECT_EQ(msg.rfind("bad.bvh:line " + std::to_string(b.line) + ": ", 0), 0u) << msg << "  (want line " << b.line << ")";
    EXPECT_NE(msg.find(b.problem), std::string::npos) << msg << "  (want: " << b.problem << ")";
  }
}

TEST(BvhImport, MissingFileIsAnErrorNamingIt) {
  auto r = plm::import_bvh("no/such/file.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().to_string(), "no/such/file.bvh: no such BVH file");
}

// A directory, FIFO, device or symbolic-link loop once read as "no such BVH file" or ended in
// "internal error" (a filesystem exception); a FIFO or /dev/zero would block or fill memory.
TEST(BvhImport, NonRegularFilesAreNamedForWhatTheyAre) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "plm_bvh_non_regular";
  fs::remove_all(dir);
  fs::create_directories(dir / "takes.bvh");
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  fs::create_symlink("gone.bvh", dir / "dangling.bvh");
  const std::string fifo = (dir / "pipe.bvh").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::pair<std::string, std::string> cases[] = {
      {(dir / "takes.bvh").string(), "a directory, expected a BVH file"},
      {fifo, "a FIFO (named pipe), expected a BVH file"},
      {"/dev/zero", "a character device, expected a BVH file"},
      {(dir / "loop_a").string(), "symbolic-link loop (too many levels of symbolic links), expected a BVH file"},
      {(dir / "dangling.bvh").string(), "dangling symbolic link to 'gone.bvh', expected a BVH file"},
  };
  for (const auto& [path, message] : cases) {
    auto r = plm::import_bvh(path);
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error().to_string(), path + ": " + message);
  }
  fs::remove_all(dir);
}

// Joints without channels cost no text but a quaternion per frame each: bounded by the file size.
TEST(BvhImport, ClipMemoryIsBoundedByTheFileSize) {
  std::string text = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n";
  for (int j = 0; j < 9000; ++j) text += " JOINT j" + std::to_string(j) + "\n {\n  OFFSET 0 0 0\n }\n";
  text += "}\nMOTION\nFrames: 400000\nFrame Time: 0.01\n";
  for (int f = 0; f < 400000; ++f) text += "0\n";
  // 400000 frames of 9001 joints would be 115 GB of quaternions from a 1.2 MB file.
  auto r = plm::parse_bvh(text, "wide.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find("more than 16 times the file's size"), std::string::npos) << r.error().to_string();
  EXPECT_EQ(r.error().where.rfind("line ", 0), 0u);
}

}  // namespace

namespace {

// The fuzzer's seed corpus doubles as a regression set: valid_* files parse,
// bad_* files give an error naming the file and a line.
TEST(BvhImport, SeedCorpusValidAndBadFiles) {
  const std::filesystem::path dir = std::filesystem::path(PLM_SOURCE_DIR) / "tests/stimuli/bvh_corpus";
  int valid = 0, bad = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    auto r = plm::import_bvh(e.path().string());
    if (name.rfind("valid_", 0) == 0) {
      EXPECT_TRUE(r.ok()) << r.error().to_string();
      ++valid;
    } else if (name.rfind("bad_", 0) == 0) {
      ASSERT_FALSE(r.ok()) << name;
      EXPECT_EQ(r.error().to_string().rfind(e.path().string() + ":line ", 0), 0u) << r.error().to_string();
      ++bad;
    }
  }
  EXPECT_GE(valid, 4);
  EXPECT_GE(bad, 10);
}

}  // namespace

namespace {

std::string header_for_tests(const std::string& motion) {
  return "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
         " JOINT j\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n" + motion;  // MOTION starts on line 16
}

void expect_error(const plm::Result<plm::BvhClip>& r, const std::string& start, const std::string& problem) {
  ASSERT_FALSE(r.ok()) << "want: " << problem;
  const std::string msg = r.error().to_string();
  EXPECT_EQ(msg.rfind(start, 0), 0u) << msg << "  (want start: " << start << ")";
  EXPECT_NE(msg.find(problem), std::string::npos) << msg << "  (want: " << problem << ")";
}

// A Frame Time of 1e-9 s once reached the gait search as a 1e9 Hz clip and crashed it.
TEST(BvhImport, AbsurdFrameTimeIsRefusedWithItsLineAndValue) {
  const std::string two_frames = "0 0 0 0 0 0\n0 0 0 0 0 0\n";
  for (const char* t : {"1e-9", "1e-300", "0.00001", "1.5", "86400"}) {
    auto r = parse_bvh(header_for_tests("MOTION\nFrames: 2\nFrame Time: " + std::string(t) + "\n" + two_frames), "ft.bvh");
    expect_error(r, "ft.bvh:line 18: ", "Frame Time '" + std::string(t) + "' s is");
    if (!r.ok()) {
      EXPECT_NE(r.error().message.find("outside 1 to 10000"), std::string::npos) << r.error().message;
    }
  }
  for (const char* t : {"0.0001", "1", "0.0083333"})
    EXPECT_TRUE(parse_bvh(header_for_tests("MOTION\nFrames: 2\nFrame Time: " + std::string(t) + "\n" + two_frames), "ft.bvh").ok()) << t;
}

// Finite but absurd numbers used to flow into the loop (a pelvis at 6e298 m, a knee bent 90 degrees).
TEST(BvhImport, AbsurdValuesAreRefusedWithLineAndJoint) {
  const std::string ok = "0 0 0 0 0 0\n";
  expect_error(parse_bvh(header_for_tests("MOTION\nFrames: 3\nFrame Time: 0.01\n" + ok + "1e300 0 0 0 0 0\n" + ok), "v.bvh"),
               "v.bvh:line 20: ", "frame 1: joint 'r': Xposition 1e+300 is 1e+300 m, beyond 1 km");
  expect_error(parse_bvh(header_for_tests("MOTION\nFrames: 2\nFrame Time: 0.01\n" + ok + "0 1001 0 0 0 0\n"), "v.bvh"),
               "v.bvh:line 20: ", "joint 'r': Yposition");
  expect_error(parse_bvh(header_for_tests("MOTION\nFrames: 2\nFrame Time: 0.01\n" + ok + "0 0 0 0 1e200 0\n"), "v.bvh"),
               "v.bvh:line 20: ", "joint 'j': Xrotation 1e+200 degrees");
  // The OFFSET makes the skeleton look like centimetres; after scaling it is still 6.5e298 m.
  std::string text = header_for_tests("MOTION\nFrames: 2\nFrame Time: 0.01\n" + ok + ok);
  text.replace(text.find("OFFSET 0 1 0"), 12, "OFFSET 0 -6.5e300 0");
  expect_error(parse_bvh(text, "o.bvh"), "o.bvh:line 8: ", "joint 'j': OFFSET value -6.5e+300 is -6.5e+298 m, beyond 1 km");
  text = header_for_tests("MOTION\nFrames: 2\nFrame Time: 0.01\n" + ok + ok);
  text.replace(text.rfind("OFFSET 0 1 0"), 12, "OFFSET 0 0 2e6");
  plm::BvhImportOptions metres;
  metres.units = LengthUnit::metres;
  expect_error(parse_bvh(text, "e.bvh", metres), "e.bvh:line 12: ", "joint 'j': End Site OFFSET value 2e+06");
  // Large but real values still load: a 900 m take in metres, a yaw unwrapped over many turns.
  EXPECT_TRUE(parse_bvh(header_for_tests("MOTION\nFrames: 2\nFrame Time: 0.01\n" + ok + "900 1 0 3600 0 -7200\n"), "v.bvh", metres).ok());
}

TEST(BvhImport, ByteOrderMarkIsAccepted) {
  const std::string text = header_for_tests("MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n");
  auto r = parse_bvh("\xEF\xBB\xBF" + text, "bom.bvh");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->clip.skeleton.joint_count(), 2);
  // Line numbers still count from the file's first line.
  expect_error(parse_bvh("\xEF\xBB\xBFHIERARCHY\nROOT r\n{\n bogus\n}\n", "bom.bvh"), "bom.bvh:line 4: ", "unexpected 'bogus'");
}

TEST(BvhImport, MessagesEscapeNonPrintableBytes) {
  const std::string nul = std::string("HIERARCHY\nROOT r\n{\n bo") + '\0' + "gus\n}\n";
  expect_error(parse_bvh(nul, "n.bvh"), "n.bvh:line 4: ", "unexpected 'bo\\x00gus'");
  expect_error(parse_bvh("HIERARCHY\nROOT r\n{\n a\x01\x7f\xff\xc3(\n}\n", "n.bvh"), "n.bvh:line 4: ",
               "unexpected 'a\\x01\\x7f\\xff\\xc3('");
  // A CR alone ends no line but must not be echoed raw either.
  expect_error(parse_bvh("HIERARCHY\nROOT r\r{\n", "n.bvh"), "n.bvh:line 2: ", "joint name 'r\\x0d{' contains a brace");
  // Valid UTF-8 stays as written.
  expect_error(parse_bvh("HIERARCHY\nROOT r\n{\n h\xc3\xbc\x66te\n}\n", "n.bvh"), "n.bvh:line 4: ", "unexpected 'h\xc3\xbc\x66te'");
  EXPECT_EQ(plm::printable(std::string("\r\n\t\0", 4)), "\\x0d\\x0a\\x09\\x00");
}

TEST(BvhImport, HugeJointNameIsRefusedByItsLength) {
  const std::string name(3 << 20, 'A');
  auto r = parse_bvh("HIERARCHY\nROOT " + name + "\n{\n OFFSET 0 0 0\n}\n", "big.bvh");
  expect_error(r, "big.bvh:line 2: ", "is 3145728 bytes, longer than 256");
  if (!r.ok()) {
    EXPECT_LT(r.error().to_string().size(), 200u);
  }
  EXPECT_TRUE(parse_bvh(header_for_tests("MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n").replace(15, 1, std::string(256, 'r')),
                        "ok.bvh").ok());
}

}  // namespace
