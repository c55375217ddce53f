// Packed float frames: the layout the kernels read, padding, and packing of
// resampled features and of a clip's native frames against the double features.
#include "metric/frame_features.h"

#include <gtest/gtest.h>

#include "metric/features.h"
#include "runtime_fixtures.h"
#include "stimuli/procedural_walker.h"

namespace {

TEST(FrameFeatures, LayoutIsRowsOfJointsPaddedToWholeChunks) {
  plm::FrameFeatures f(2, 21);
  EXPECT_EQ(f.frames(), 2);
  EXPECT_EQ(f.joints(), 21);
  EXPECT_EQ(f.stride(), 24);
  f.set_position(1, 20, 1.5, -2.0, 3.25);
  f.set_velocity(1, 3, 0.5, 0.25, -1.0);
  f.set_rotation(0, 7, 0.5, 0.5, -0.5, 0.5);
  const float* p = f.positions(1);
  EXPECT_EQ(p[20], 1.5f);
  EXPECT_EQ(p[24 + 20], -2.0f);
  EXPECT_EQ(p[48 + 20], 3.25f);
  EXPECT_EQ(f.positions(0)[20], 0.0f);  // the other frame untouched
  EXPECT_EQ(f.velocities(1)[3], 0.5f);
  EXPECT_EQ(f.velocities(1)[48 + 3], -1.0f);
  const float* r = f.rotations(0);
  EXPECT_EQ(r[7], 0.5f);
  EXPECT_EQ(r[3 * 24 + 7], 0.5f);
  // Unset joints and the padding hold the identity rotation and zero positions.
  for (int k = 0; k < 24; ++k) {
    if (k == 7) continue;
    EXPECT_EQ(r[k], 1.0f) << k;
    EXPECT_EQ(r[24 + k], 0.0f) << k;
  }
  EXPECT_EQ(f.positions(1)[23], 0.0f);
}

TEST(FrameFeatures, StrideIsAMultipleOfTheLanes) {
  EXPECT_EQ(plm::FrameFeatures(1, 0).stride(), 0);
  EXPECT_EQ(plm::FrameFeatures(1, 1).stride(), 8);
  EXPECT_EQ(plm::FrameFeatures(1, 8).stride(), 8);
  EXPECT_EQ(plm::FrameFeatures(1, 9).stride(), 16);
  EXPECT_TRUE(plm::FrameFeatures().empty());
}

TEST(FrameFeatures, AppendAndSubsetKeepFrames) {
  plm::FrameFeatures a(2, 3), b(1, 3), other(1, 4);
  a.set_position(0, 1, 1, 2, 3);
  a.set_position(1, 1, 4, 5, 6);
  b.set_position(0, 2, 7, 8, 9);
  EXPECT_FALSE(a.append(other));
  EXPECT_EQ(a.frames(), 2);
  ASSERT_TRUE(a.append(b));
  ASSERT_EQ(a.frames(), 3);
  EXPECT_EQ(a.positions(2)[2], 7.0f);
  EXPECT_EQ(a.positions(1)[1], 4.0f);
  const plm::FrameFeatures s = a.subset({2, 0});
  ASSERT_EQ(s.frames(), 2);
  EXPECT_EQ(s.positions(0)[2], 7.0f);
  EXPECT_EQ(s.positions(1)[8 + 1], 2.0f);
  plm::FrameFeatures empty;
  ASSERT_TRUE(empty.append(b));
  EXPECT_EQ(empty.joints(), 3);
  EXPECT_EQ(empty.frames(), 1);
}

TEST(FrameFeatures, JointSubsetKeepsTheChosenJointsInOrder) {
  plm::FrameFeatures f(2, 10);
  f.set_position(1, 9, 1, 2, 3);
  f.set_velocity(1, 2, 4, 5, 6);
  f.set_rotation(0, 9, 0, 1, 0, 0);
  const plm::FrameFeatures s = f.joint_subset({9, 2});
  ASSERT_EQ(s.joints(), 2);
  ASSERT_EQ(s.frames(), 2);
  EXPECT_EQ(s.stride(), 8);
  EXPECT_EQ(s.positions(1)[0], 1.0f);
  EXPECT_EQ(s.positions(1)[16], 3.0f);
  EXPECT_EQ(s.velocities(1)[1], 4.0f);
  EXPECT_EQ(s.rotations(0)[8], 1.0f);  // x of joint 9
  EXPECT_EQ(s.rotations(0)[1], 1.0f);  // joint 2 unset: the identity
  EXPECT_EQ(s.rotations(0)[2], 1.0f);  // padding: the identity
}

TEST(FrameFeatures, RotationsAreStoredNormalised) {
  plm::FrameFeatures f(1, 1);
  f.set_rotation(0, 0, 2, 0, 0, 2);
  EXPECT_FLOAT_EQ(f.rotations(0)[0], 0.70710678f);
  EXPECT_FLOAT_EQ(f.rotations(0)[24], 0.70710678f);
}

TEST(FrameFeatures, PackFeaturesRoundsTheSamplesToFloat) {
  const plm::WalkerFeatures w = plm::testing::random_features(5, 21, 3);
  const plm::FrameFeatures f = plm::pack_features(w);
  ASSERT_EQ(f.frames(), 5);
  ASSERT_EQ(f.joints(), 21);
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 21; ++k)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(f.positions(i)[c * 24 + k], static_cast<float>(w.positions[i][k][c]));
        EXPECT_EQ(f.velocities(i)[c * 24 + k], static_cast<float>(w.velocities[i][k][c]));
        EXPECT_FLOAT_EQ(f.rotations(i)[(c + 1) * 24 + k], static_cast<float>(w.rotations[i][k].vec()[c]));
      }
}

TEST(FrameFeatures, PackFramesMatchesTheFramesMetricFrameDistanceCompares) {
  const plm::Walker w = plm::testing::procedural_walkers(1)[0];
  const plm::FrameFeatures f = plm::pack_frames(w);
  ASSERT_EQ(f.frames(), w.loop.frame_count());
  for (int frame : {0, 1, f.frames() / 2, f.frames() - 1}) {
    const plm::WalkerFeatures d = plm::frame_features(w, frame);
    for (int k = 0; k < 21; ++k)
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(f.positions(frame)[c * 24 + k], d.positions[0][k][c], 1e-6) << frame << " " << k;
        EXPECT_NEAR(f.velocities(frame)[c * 24 + k], d.velocities[0][k][c], 1e-5) << frame << " " << k;
        EXPECT_NEAR(f.rotations(frame)[(c + 1) * 24 + k], d.rotations[0][k].vec()[c], 1e-7);
      }
  }
}

TEST(FrameFeatures, OpenClipEndsUseOneSidedDifferences) {
  plm::Clip c;
  c.skeleton = plm::mannequin_skeleton();
  c.frame_rate = 10.0;
  for (int f = 0; f < 3; ++f) {
    plm::Pose p;
    p.local_rotations.assign(c.skeleton.joint_count(), plm::Quat::Identity());
    p.root_translation = plm::Vec3(0.1 * f * f, 0, 0);  // x = 0, 0.1, 0.4
    c.frames.push_back(p);
  }
  const plm::FrameFeatures open = plm::pack_clip(c, false), loop = plm::pack_clip(c, true);
  EXPECT_NEAR(open.velocities(0)[0], 1.0, 1e-6);              // (0.1 − 0) · 10
  EXPECT_NEAR(open.velocities(1)[0], 2.0, 1e-6);              // (0.4 − 0) · 10 / 2
  EXPECT_NEAR(open.velocities(2)[0], 3.0, 1e-6);              // (0.4 − 0.1) · 10
  EXPECT_NEAR(loop.velocities(0)[0], (0.1 - 0.4) * 5, 1e-6);  // wraps to the last frame
}

}  // namespace
