// Motion maps: hand-computed distances, invariance to where and which way the walker is,
// valleys one period apart, the figure writer a tool installs and the plain PNG.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <numbers>

#include "stimuli/motion_map.h"
#include "stimuli/png.h"

namespace plm {
namespace {


// Root plus one child one metre above it.
Clip two_joint_clip(const std::vector<Quat>& root_rot, const std::vector<Vec3>& root_pos, const std::vector<Quat>& child_rot) {
  Clip c;
  c.skeleton.names = {"root", "child"};
  c.skeleton.parents = {-1, 0};
  c.skeleton.offsets = {Vec3::Zero(), Vec3(0, 1, 0)};
  c.skeleton.end_offsets = {Vec3::Zero(), Vec3::Zero()};
  c.frame_rate = 10;
  for (size_t f = 0; f < root_rot.size(); ++f) {
    Pose p;
    p.root_translation = root_pos[f];
    p.local_rotations = {root_rot[f], child_rot[f]};
    c.frames.push_back(p);
  }
  return c;
}

// A swinging two-segment leg with a period of `period` frames, walking forward.
Clip swinging_clip(int frames, double period, double speed_per_frame, double heading) {
  Clip c;
  c.skeleton.names = {"root", "thigh", "calf", "foot"};
  c.skeleton.parents = {-1, 0, 1, 2};
  c.skeleton.offsets = {Vec3::Zero(), Vec3(0.1, 0, 0), Vec3(0, -0.45, 0), Vec3(0, -0.45, 0)};
  c.skeleton.end_offsets.assign(4, Vec3::Zero());
  c.frame_rate = 120;
  const Quat yaw = axis_angle(Vec3::UnitY(), heading);
  for (int f = 0; f < frames; ++f) {
    const double phi = 2 * std::numbers::pi * f / period;
    Pose p;
    p.root_translation = yaw * Vec3(0, 0.9, speed_per_frame * f);
    p.local_rotations = {yaw, axis_angle(Vec3::UnitX(), 0.5 * std::sin(phi)),
                         axis_angle(Vec3::UnitX(), 0.4 + 0.4 * std::sin(phi - 1)), Quat::Identity()};
    c.frames.push_back(p);
  }
  return c;
}

TEST(MotionMap, HandComputedDistances) {
  const Quat I = Quat::Identity();
  // Frame 0: child straight up. Frame 1: root rolled 90 degrees about Z (no heading change), the
  // child now at (-1, 0, 0).
  // Frame 2: everything raised 0.1 m.
  const Clip c = two_joint_clip({I, axis_angle(Vec3::UnitZ(), std::numbers::pi / 2), I},
                                {Vec3::Zero(), Vec3::Zero(), Vec3(0, 0.1, 0)}, {I, I, I});
  const Eigen::MatrixXd M = motion_map(c, c);
  ASSERT_EQ(M.rows(), 3);
  ASSERT_EQ(M.cols(), 3);
  EXPECT_NEAR(M(0, 0), 0, 1e-12);
  EXPECT_NEAR(M(0, 1), std::sqrt(2.0) / 2, 1e-12);  // root 0, child sqrt(2), mean of the two
  EXPECT_NEAR(M(1, 0), M(0, 1), 1e-12);
  EXPECT_NEAR(M(0, 2), 0.1, 1e-12);  // vertical position is kept
}

TEST(MotionMap, IgnoresRootHorizontalPositionAndHeading) {
  const Clip a = swinging_clip(100, 40, 0.0, 0.0);
  const Clip b = swinging_clip(100, 40, 0.012, 1.2);  // walking, turned by 1.2 rad
  const Eigen::MatrixXd Maa = motion_map(a, a), Mab = motion_map(a, b);
  EXPECT_LT((Maa - Mab).cwiseAbs().maxCoeff(), 1e-9);
  // Rectangular for two clips of different lengths.
  const Clip c = swinging_clip(60, 40, 0.0, 0.0);
  EXPECT_EQ(motion_map(a, c).rows(), 100);
  EXPECT_EQ(motion_map(a, c).cols(), 60);
}

TEST(MotionMap, ValleysOnePeriodApart) {
  const Clip a = swinging_clip(200, 50, 0.01, 0.3);
  const Eigen::MatrixXd M = motion_map(a, a);
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GE(M.minCoeff(), 0.0);
  for (int i = 0; i + 100 < 200; i += 7) {
    EXPECT_NEAR(M(i, i + 50), 0, 1e-9);
    EXPECT_NEAR(M(i, i + 100), 0, 1e-9);
    EXPECT_GT(M(i, i + 25), 0.02);  // half a period: the leg is elsewhere
  }
}

TEST(MotionMap, WriterInstalledByTheToolGetsMapPathAndLines) {
  Eigen::MatrixXd M(4, 4);
  M << 0, 1, 2, 3, 1, 0, 1, 2, 2, 1, 0, 1, 3, 2, 1, 0;
  std::string seen_path;
  std::optional<double> seen_period;
  Eigen::Index seen_rows = 0;
  set_motion_map_writer([&](const Eigen::MatrixXd& m, const std::string& path, const MotionMapLines& lines) -> Status {
    seen_rows = m.rows(), seen_path = path, seen_period = lines.period_frames;
    return Ok{};
  });
  EXPECT_TRUE(write_motion_map_png(M, "map.png", {2.0, {}}).ok());
  set_motion_map_writer({});  // back to the plain PNG for the other tests
  EXPECT_EQ(seen_rows, 4);
  EXPECT_EQ(seen_path, "map.png");
  ASSERT_TRUE(seen_period.has_value());
  EXPECT_EQ(*seen_period, 2.0);
}

TEST(Png, WritesValidFileAndRefusesBadInput) {
  const std::string path = testing::TempDir() + "plm_motion_map_test.png";
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(300, 200).cwiseAbs();
  ASSERT_TRUE(write_motion_map_png(M, path, {{50.0}, {}}).ok());
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 33u);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  EXPECT_TRUE(std::equal(signature, signature + 8, bytes.begin()));
  auto be32 = [&](size_t o) { return (bytes[o] << 24) | (bytes[o + 1] << 16) | (bytes[o + 2] << 8) | bytes[o + 3]; };
  EXPECT_EQ(be32(16), 200);  // IHDR width: columns, one pixel per frame pair
  EXPECT_EQ(be32(20), 300);  // IHDR height: rows
  std::remove(path.c_str());

  const auto unwritable = write_png_rgb("/nonexistent-plm-dir/x.png", 2, 2, std::vector<unsigned char>(12));
  ASSERT_FALSE(unwritable.ok());
  EXPECT_NE(unwritable.error().to_string().find("/nonexistent-plm-dir/x.png"), std::string::npos);
  EXPECT_FALSE(write_png_rgb(path, 2, 2, std::vector<unsigned char>(11)).ok());
  EXPECT_FALSE(write_png_rgb(path, 0, 2, {}).ok());
  EXPECT_FALSE(write_motion_map_png(Eigen::MatrixXd(), path).ok());
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(3, 3);
  bad(1, 1) = std::nan("");
  EXPECT_FALSE(write_motion_map_png(bad, path).ok());
}

}  // namespace
}  // namespace plm
