// Retargeting onto the mannequin: rest-pose independence on a synthetic
// source (planted truth), and agreement of the same take on different real
// skeletons, with a different take as the negative control.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "matchers.h"
#include "stimuli/bvh_import.h"
#include "stimuli/forward_kinematics.h"
#include "stimuli/joint_map.h"
#include "stimuli/retarget.h"

namespace {

using namespace plm;
using namespace plm::mannequin_joint;

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// Rest bone direction of mannequin joint j (towards its first child or end).
Vec3 bone_of(int j) {
  const Skeleton& m = mannequin_skeleton();
  if (m.end_offsets[j].norm() > 0) return m.end_offsets[j];
  return m.offsets[m.children(j)[0]];
}

// A source skeleton like the mannequin but in a T-pose (arms along ±X), and
// random motion on it.
Clip tpose_source(int frames) {
  Clip c;
  c.skeleton = mannequin_skeleton();
  Skeleton& s = c.skeleton;
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1 : -1;
    s.offsets[side == 0 ? forearm_l : forearm_r] = Vec3(0.29 * x, 0, 0);
    s.offsets[side == 0 ? hand_l : hand_r] = Vec3(0.25 * x, 0, 0);
    s.end_offsets[side == 0 ? hand_l : hand_r] = Vec3(0.18 * x, 0, 0);
  }
  for (int j = 0; j < count; ++j) s.names[j] = "src_" + s.names[j];
  c.frame_rate = 100;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int f = 0; f < frames; ++f) {
    Pose p;
    p.root_translation = Vec3(0.1 * u(rng), 0.95 + 0.02 * u(rng), 0.01 * f);
    for (int j = 0; j < count; ++j)
      p.local_rotations.push_back(axis_angle(Vec3(u(rng), u(rng), u(rng)), 0.7 * u(rng)));
    c.frames.push_back(p);
  }
  return c;
}

// Re-expresses a clip on a skeleton whose bones at joint j are turned by
// rest[j] (child offsets and end offset rotated), keeping every global
// position: G'_j = G_j·rest_j⁻¹, so L'_j = rest_p·L_j·rest_j⁻¹.
Clip with_rest(const Clip& c, const std::vector<Quat>& rest) {
  Clip o = c;
  Skeleton& s = o.skeleton;
  for (int j = 0; j < s.joint_count(); ++j) {
    if (s.parents[j] >= 0) s.offsets[j] = rest[s.parents[j]] * c.skeleton.offsets[j];
    s.end_offsets[j] = rest[j] * c.skeleton.end_offsets[j];
  }
  for (size_t f = 0; f < c.frames.size(); ++f)
    for (int j = 0; j < s.joint_count(); ++j) {
      const int p = s.parents[j];
      const Quat rp = p >= 0 ? rest[p] : Quat::Identity();
      o.frames[f].local_rotations[j] = rp * c.frames[f].local_rotations[j] * rest[j].conjugate();
    }
  return o;
}

JointMap identity_map(const Skeleton& s) {
  std::string json = "{";
  for (int j = 0; j < count; ++j)
    json += (j ? ",\"" : "\"") + mannequin_skeleton().names[j] + "\":\"" + s.names[j] + "\"";
  auto m = parse_joint_map(json + "}", "synthetic", s);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  return *m;
}

void expect_same_positions(const Clip& a, const Clip& b) {
  for (size_t f = 0; f < a.frames.size(); ++f) {
    auto ga = forward_kinematics(a.skeleton, a.frames[f]), gb = forward_kinematics(b.skeleton, b.frames[f]);
    for (int j = 0; j < a.skeleton.joint_count(); ++j) EXPECT_VEC3_NEAR(ga.positions[j], gb.positions[j], 1e-9);
  }
}

TEST(Retarget, BoneDirectionsFollowTheSource) {
  const Clip src = tpose_source(20);
  auto out = retarget_to_mannequin(src, identity_map(src.skeleton));
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  ASSERT_EQ(out->frame_count(), 20);
  EXPECT_EQ(out->frame_rate, 100);
  for (int f = 0; f < 20; ++f) {
    auto gs = forward_kinematics(src.skeleton, src.frames[f]);
    auto gm = forward_kinematics(out->skeleton, out->frames[f]);
    for (int j : {spine, neck, clavicle_l, upperarm_l, forearm_l, thigh_l, calf_l, foot_l, upperarm_r, calf_r}) {
      const int c = mannequin_skeleton().children(j)[0];
      EXPECT_LT(angle_deg(gs.positions[c] - gs.positions[j], gm.positions[c] - gm.positions[j]), 1e-6) << j;
    }
  }
}

TEST(Retarget, TPoseAndAPoseRestGiveTheSamePoses) {
  const Clip t = tpose_source(20);
  std::vector<Quat> rest(count, Quat::Identity());
  // A-pose: each arm bone turned 45 degrees down about the forward axis.
  for (int j : {upperarm_l, forearm_l, hand_l}) rest[j] = axis_angle(Vec3::UnitZ(), -M_PI / 4);
  for (int j : {upperarm_r, forearm_r, hand_r}) rest[j] = axis_angle(Vec3::UnitZ(), M_PI / 4);
  const Clip a = with_rest(t, rest);
  expect_same_positions(t, a);
  auto rt = retarget_to_mannequin(t, identity_map(t.skeleton));
  auto ra = retarget_to_mannequin(a, identity_map(a.skeleton));
  ASSERT_TRUE(rt.ok() && ra.ok());
  for (int f = 0; f < 20; ++f)
    for (int j = 0; j < count; ++j)
      EXPECT_LT(angle_between(rt->frames[f].local_rotations[j], ra->frames[f].local_rotations[j]), 1e-6) << j;
  // Negative control: the same rest change without re-expressing the motion
  // (a different motion) does change the result.
  Clip wrong = a;
  wrong.frames = t.frames;
  auto rw = retarget_to_mannequin(wrong, identity_map(wrong.skeleton));
  ASSERT_TRUE(rw.ok());
  EXPECT_GT(angle_between(rt->frames[3].local_rotations[forearm_l], rw->frames[3].local_rotations[forearm_l]), 0.1);
}

TEST(Retarget, BonesAlongXGiveTheSameBoneDirections) {
  // Bandai-style rig: every bone laid out along local +X at rest.
  const Clip t = tpose_source(20);
  const Skeleton& s = t.skeleton;
  std::vector<Quat> rest(count, Quat::Identity());
  for (int j = 0; j < count; ++j) {
    const Vec3 d = s.end_offsets[j].norm() > 0 ? s.end_offsets[j]
                   : s.children(j).empty()    ? Vec3::UnitX()
                                              : s.offsets[s.children(j)[0]];
    rest[j] = rotation_between(d.normalized(), Vec3::UnitX());
  }
  const Clip x = with_rest(t, rest);
  expect_same_positions(t, x);
  auto rt = retarget_to_mannequin(t, identity_map(t.skeleton));
  auto rx = retarget_to_mannequin(x, identity_map(x.skeleton));
  ASSERT_TRUE(rt.ok() && rx.ok());
  for (int f = 0; f < 20; ++f) {
    auto gt = forward_kinematics(rt->skeleton, rt->frames[f]);
    auto gx = forward_kinematics(rx->skeleton, rx->frames[f]);
    // Pelvis and chest orientations are built from joint positions: exact.
    EXPECT_LT(angle_between(gt.rotations[pelvis], gx.rotations[pelvis]), 1e-6);
    EXPECT_LT(angle_between(gt.rotations[chest], gx.rotations[chest]), 1e-6);
    // Every other bone points the same way (its twist about the bone axis is
    // the rig's own convention, so only the direction is compared).
    for (int j = 0; j < count; ++j) {
      if (j == pelvis || j == chest) continue;
      EXPECT_LT(angle_deg(gt.rotations[j] * bone_of(j), gx.rotations[j] * bone_of(j)), 1e-5) << j;
      EXPECT_VEC3_NEAR(gt.positions[j], gx.positions[j], 1e-9);
    }
  }
}

TEST(Retarget, MissingLegJointIsAnError) {
  const Clip t = tpose_source(2);
  JointMap m = identity_map(t.skeleton);
  m.source[calf_l] = -1;
  auto r = retarget_to_mannequin(t, m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("calf_l"), std::string::npos) << r.error().to_string();
}

// ---- real files ----

std::filesystem::path mocap() { return PLM_MOCAP_DIR; }

Clip retargeted(const std::string& file, int first_frame) {
  BvhImportOptions o;
  o.first_frame = first_frame;
  auto r = import_bvh((mocap() / file).string(), o);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  auto m = detect_joint_map(r->clip.skeleton, file);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  auto c = retarget_to_mannequin(r->clip, *m);
  EXPECT_TRUE(c.ok()) << c.error().to_string();
  return *c;
}

struct GroupStats {
  double median, p95;
};

// Per weight group, the angle (degrees) between the two clips' GLOBAL bone
// directions over their common frames (pelvis: full orientation).
std::vector<GroupStats> compare(const Clip& a, const Clip& b) {
  const WeightGroups& groups = mannequin_weight_groups();
  const int n = std::min(a.frame_count(), b.frame_count());
  std::vector<GroupStats> out;
  for (int g = 0; g < groups.group_count(); ++g) {
    std::vector<double> d;
    for (int f = 0; f < n; ++f) {
      auto ga = forward_kinematics(a.skeleton, a.frames[f]), gb = forward_kinematics(b.skeleton, b.frames[f]);
      for (int j : groups.joints[g])
        d.push_back(j == pelvis ? angle_between(ga.rotations[j], gb.rotations[j]) * 180 / M_PI
                                : angle_deg(ga.rotations[j] * bone_of(j), gb.rotations[j] * bone_of(j)));
    }
    std::sort(d.begin(), d.end());
    out.push_back({d[d.size() / 2], d[d.size() * 95 / 100]});
  }
  return out;
}

TEST(RetargetReal, SameTakeOnMotionBuilderAndDazSkeletonsAgrees) {
  if (!std::filesystem::exists(mocap() / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << mocap();
  // Both files carry a non-captured frame 0 (T-pose / zero pose); skip it.
  const Clip mb = retargeted("cmu-mb/07_01.bvh", 1);
  const Clip daz = retargeted("misc/cmu-daz_07_01.bvh", 1);
  ASSERT_EQ(mb.frame_count(), daz.frame_count());
  const auto s = compare(mb, daz);
  // Measured (degrees, median / 95th percentile), in group order head,
  // pelvis, clavicle, upperarm, forearm, hand, thigh, calf, toe:
  //   5.8/8.8  4.4/5.8  29.1/33.7  4.9/7.4  20.2/21.3  32.3/43.9  7.6/11.2  4.1/6.1  6.6/14.9
  // The clavicle, forearm and hand differ by a near-constant offset (small
  // spread between median and p95): the Daz conversion copied joint angles
  // onto a rig whose rest pose bends the elbow 17 degrees and places the
  // collar differently, so the Daz figure itself holds its arms otherwise.
  const double median_bound[] = {7, 6, 31, 6, 22, 35, 9, 5.5, 8};
  const double p95_bound[] = {10, 7, 36, 9, 23, 47, 13, 7.5, 17};
  const auto& names = mannequin_weight_groups().names;
  for (size_t g = 0; g < s.size(); ++g) {
    EXPECT_LT(s[g].median, median_bound[g]) << names[g];
    EXPECT_LT(s[g].p95, p95_bound[g]) << names[g];
  }
  // Negative control: a different subject's take (08_01) against 07_01 is
  // clearly further apart on the groups where both rigs share geometry.
  // Measured medians: head 12.0, pelvis 9.6, upperarm 16.3, thigh 16.6,
  // calf 12.6, toe 22.0.
  const Clip other = retargeted("cmu-mb/08_01.bvh", 1);
  const auto o = compare(mb, other);
  for (size_t g : {0u, 1u, 3u, 6u, 7u, 8u}) {
    EXPECT_GT(o[g].median, 1.8 * s[g].median) << names[g];
    EXPECT_GT(o[g].median, median_bound[g]) << names[g];
  }
}

TEST(RetargetReal, CmuUnitsAndMetresGiveTheSamePoses) {
  if (!std::filesystem::exists(mocap() / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << mocap();
  // 994 vs 995 frames: the metre copy has one extra frame at the end.
  const Clip cmu = retargeted("cmu-max/131_01.bvh", 0);
  const Clip m = retargeted("misc/bvh11_scaled_131_01.bvh", 0);
  ASSERT_EQ(cmu.frame_count(), 994);
  ASSERT_EQ(m.frame_count(), 995);
  double worst = 0, worst_pos = 0;
  for (int f = 0; f < cmu.frame_count(); ++f) {
    for (int j = 0; j < count; ++j)
      worst = std::max(worst, angle_between(cmu.frames[f].local_rotations[j], m.frames[f].local_rotations[j]));
    worst_pos = std::max(worst_pos, (cmu.frames[f].root_translation - m.frames[f].root_translation).norm());
  }
  // Measured: at most about 0.01 degree (values rounded differently).
  EXPECT_LT(worst * 180 / M_PI, 0.5);
  EXPECT_LT(worst_pos, 0.005);
}

TEST(RetargetReal, EveryManifestSkeletonRetargetsWithFeetOnTheFloor) {
  if (!std::filesystem::exists(mocap() / "MANIFEST.csv")) GTEST_SKIP() << "shared mocap folder absent: " << mocap();
  for (const char* f : {"cmu-mb/02_01.bvh", "cmu-daz/12_01.bvh", "cmu-max/131_02.bvh",
                        "bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-2_walk_feminine_001.bvh"}) {
    const Clip c = retargeted(f, 1);
    ASSERT_GT(c.frame_count(), 100) << f;
    // Pelvis at a standing height and the lowest toe near the floor at mid-take.
    auto g = forward_kinematics(c.skeleton, c.frames[c.frame_count() / 2]);
    EXPECT_GT(g.positions[pelvis].y(), 0.8) << f;
    EXPECT_LT(g.positions[pelvis].y(), 1.1) << f;
    EXPECT_LT(std::min(g.positions[toe_l].y(), g.positions[toe_r].y()), 0.1) << f;
    EXPECT_GT(std::min(g.positions[toe_l].y(), g.positions[toe_r].y()), -0.03) << f;
    // Upright: the head above the pelvis.
    EXPECT_GT(g.positions[head].y() - g.positions[pelvis].y(), 0.4) << f;
  }
}

}  // namespace
