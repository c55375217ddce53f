#include "stimuli/forward_kinematics.h"

#include <cmath>

#include "matchers.h"
#include "stimuli/mannequin.h"

namespace plm {

// A 3-joint chain along +Y, root at (1,0,0); elbow bent 90° about Z.
TEST(ForwardKinematics, HandComputedChain) {
  Skeleton s;
  s.names = {"root", "upper", "lower"};
  s.parents = {-1, 0, 1};
  s.offsets = {Vec3(1, 0, 0), Vec3(0, 2, 0), Vec3(0, 3, 0)};
  s.end_offsets = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  Pose p;
  p.root_translation = Vec3(0, 0, 5);
  p.local_rotations = {Quat::Identity(), axis_angle(Vec3::UnitZ(), M_PI / 2), Quat::Identity()};
  const GlobalPose g = forward_kinematics(s, p);
  EXPECT_VEC3_NEAR(g.positions[0], Vec3(1, 0, 5), 1e-12);
  EXPECT_VEC3_NEAR(g.positions[1], Vec3(1, 2, 5), 1e-12);
  // (0,3,0) rotated 90° about Z is (−3,0,0).
  EXPECT_VEC3_NEAR(g.positions[2], Vec3(-2, 2, 5), 1e-12);
}

TEST(ForwardKinematics, RootRotationCarriesChildren) {
  Skeleton s;
  s.names = {"root", "child"};
  s.parents = {-1, 0};
  s.offsets = {Vec3::Zero(), Vec3(1, 0, 0)};
  s.end_offsets = {Vec3::Zero(), Vec3::Zero()};
  Pose p;
  p.local_rotations = {axis_angle(Vec3::UnitY(), M_PI / 2), Quat::Identity()};
  // (1,0,0) rotated 90° about Y is (0,0,−1).
  EXPECT_VEC3_NEAR(forward_kinematics(s, p).positions[1], Vec3(0, 0, -1), 1e-12);
}

TEST(ForwardKinematics, MarkedJointsGetExactlyTheFullValuesAndTheRestZero) {
  // The left leg's chain of the mannequin in a bent pose: bit for bit the
  // full computation's values there (the generator's contact solve relies on
  // it), zero and the identity elsewhere.
  const Skeleton& s = mannequin_skeleton();
  Pose p;
  p.root_translation = Vec3(0.1, 0.9, -0.2);
  for (int j = 0; j < s.joint_count(); ++j)
    p.local_rotations.push_back(axis_angle(Vec3(1, 0.3 * j, -0.2).normalized(), 0.05 * (j + 1)));
  std::vector<char> chain(s.joint_count(), 0);
  for (int j = mannequin_joint::toe_l; j >= 0; j = s.parents[j]) chain[j] = 1;
  const GlobalPose full = forward_kinematics(s, p), part = forward_kinematics(s, p, chain);
  int marked = 0;
  for (int j = 0; j < s.joint_count(); ++j) {
    if (chain[j]) {
      ++marked;
      EXPECT_EQ(part.positions[j], full.positions[j]) << s.names[j];
      EXPECT_EQ(part.rotations[j].coeffs(), full.rotations[j].coeffs()) << s.names[j];
    } else {
      EXPECT_EQ(part.positions[j], Vec3::Zero()) << s.names[j];
      EXPECT_EQ(part.rotations[j].coeffs(), Quat::Identity().coeffs()) << s.names[j];
    }
  }
  EXPECT_EQ(marked, 5);  // pelvis, thigh, calf, foot, toe
  EXPECT_NE(full.positions[mannequin_joint::head], Vec3::Zero());
}

TEST(Mannequin, RestPoseStandsOnTheFloor) {
  const Skeleton& s = mannequin_skeleton();
  ASSERT_EQ(s.validate(), "");
  Pose p;
  p.root_translation = Vec3(0, mannequin_pelvis_height(), 0);
  p.local_rotations.assign(s.joint_count(), Quat::Identity());
  const GlobalPose g = forward_kinematics(s, p);
  EXPECT_NEAR(g.positions[mannequin_joint::foot_l].y(), 0.08, 1e-12);
  EXPECT_GT(g.positions[mannequin_joint::upperarm_l].x(), 0.0);  // left is +X
  EXPECT_NEAR(g.positions[mannequin_joint::head].y() + s.end_offsets[mannequin_joint::head].y(), 1.76, 0.02);
}

}  // namespace plm
