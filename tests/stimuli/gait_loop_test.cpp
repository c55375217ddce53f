// Gait loops: period detection (full cycle, not half stride), steadiest stretch, blending,
// walk-in-place frame, seam error; synthetic walks with planted truth, then the real files.
#include <gtest/gtest.h>

#include <cstdio>
#include <cmath>
#include <functional>

#include "stimuli/forward_kinematics.h"
#include "stimuli/gait_loop.h"

namespace plm {
namespace {


// A 15-joint stick walker: Y up, facing +Z, left = +X.
Skeleton stick_skeleton() {
  Skeleton s;
  auto add = [&](const char* name, int parent, Vec3 off) {
    s.names.push_back(name);
    s.parents.push_back(parent);
    s.offsets.push_back(off);
    s.end_offsets.push_back(Vec3::Zero());
  };
  add("pelvis", -1, {0, 0, 0});
  add("spine", 0, {0, 0.25, 0});
  add("head", 1, {0, 0.35, 0});
  add("thigh_l", 0, {0.1, 0, 0});
  add("calf_l", 3, {0, -0.45, 0});
  add("foot_l", 4, {0, -0.45, 0.02});
  add("thigh_r", 0, {-0.1, 0, 0});
  add("calf_r", 6, {0, -0.45, 0});
  add("foot_r", 7, {0, -0.45, 0.02});
  add("upperarm_l", 1, {0.18, 0.2, 0});
  add("forearm_l", 9, {0, -0.3, 0});
  add("hand_l", 10, {0, -0.25, 0});
  add("upperarm_r", 1, {-0.18, 0.2, 0});
  add("forearm_r", 12, {0, -0.3, 0});
  add("hand_r", 13, {0, -0.25, 0});
  return s;
}

// How the synthetic walker moves at time t (seconds).
struct WalkSpec {
  double period_s = 1.1;    // gait cycle
  double frame_rate = 120;
  double duration_s = 4.4;
  double speed = 1.3;       // m/s forward
  double heading0 = 0.0;    // planted constant heading, radians
  std::function<double(double)> amplitude = [](double) { return 1.0; };  // 0 = standing
  std::function<double(double)> turn = [](double) { return 0.0; };       // extra heading at t
};

Pose walk_pose(const WalkSpec& w, double t, double z_travelled) {
  const double phi = 2 * std::numbers::pi * t / w.period_s;
  const double a = w.amplitude(t);
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY();
  Pose p;
  p.local_rotations.assign(15, Quat::Identity());
  const double heading = w.heading0 + w.turn(t);
  // Pelvis yaw oscillation rides on the heading; the legs and arms swing in mirrored phase.
  p.local_rotations[0] = axis_angle(Y, heading) * axis_angle(Y, a * 0.1 * std::sin(phi));
  p.local_rotations[3] = axis_angle(X, -a * 0.45 * std::sin(phi));
  p.local_rotations[6] = axis_angle(X, -a * 0.45 * std::sin(phi + std::numbers::pi));
  p.local_rotations[4] = axis_angle(X, a * (0.5 + 0.5 * std::sin(phi - std::numbers::pi / 2)) * 0.7);
  p.local_rotations[7] = axis_angle(X, a * (0.5 + 0.5 * std::sin(phi + std::numbers::pi / 2)) * 0.7);
  p.local_rotations[5] = axis_angle(X, a * 0.2 * std::sin(phi + 0.5));
  p.local_rotations[8] = axis_angle(X, a * 0.2 * std::sin(phi + 0.5 + std::numbers::pi));
  p.local_rotations[9] = axis_angle(X, a * 0.35 * std::sin(phi + std::numbers::pi));
  p.local_rotations[12] = axis_angle(X, a * 0.35 * std::sin(phi));
  p.local_rotations[10] = axis_angle(X, -0.3 - a * 0.15 * std::sin(phi + std::numbers::pi - 0.3));
  p.local_rotations[13] = axis_angle(X, -0.3 - a * 0.15 * std::sin(phi - 0.3));
  p.local_rotations[1] = axis_angle(Y, -a * 0.08 * std::sin(phi));
  // Lateral sway once per cycle, vertical bob twice per cycle, forward travel along the heading.
  const Vec3 local(a * 0.03 * std::sin(phi), 0.95 + a * 0.02 * std::cos(2 * phi), z_travelled);
  p.root_translation = axis_angle(Y, w.heading0) * local;
  return p;
}

// Integrates the travel so that turns and standing phases move the walker consistently.
Clip synthetic_walk(const WalkSpec& w) {
  Clip c;
  c.skeleton = stick_skeleton();
  c.frame_rate = w.frame_rate;
  const int n = static_cast<int>(std::lround(w.duration_s * w.frame_rate));
  Vec3 pos(0, 0, 0);
  for (int f = 0; f < n; ++f) {
    const double t = f / w.frame_rate;
    Pose p = walk_pose(w, t, 0.0);
    const Vec3 sway = p.root_translation;
    const double heading = w.heading0 + w.turn(t);
    p.root_translation = sway + pos;
    c.frames.push_back(p);
    pos += axis_angle(Vec3::UnitY(), heading) * Vec3(0, 0, w.speed * w.amplitude(t) / w.frame_rate);
  }
  return c;
}

double mean_root_heading(const Clip& c) {
  double s = 0, k = 0;
  for (const Pose& p : c.frames) s += std::sin(heading_of(p.local_rotations[0])), k += std::cos(heading_of(p.local_rotations[0]));
  return std::atan2(s, k);
}

TEST(GaitLoop, DetectsKnownPeriodWithinOneFrame) {
  for (double period : {0.9, 1.1, 1.5}) {
    WalkSpec w;
    w.period_s = period;
    w.duration_s = 4 * period;
    const auto loop = make_gait_loop(synthetic_walk(w));
    ASSERT_TRUE(loop.ok()) << loop.error().to_string();
    EXPECT_NEAR(loop->period_frames, period * 120, 1.0) << "period " << period;
    EXPECT_NEAR(loop->period_s, period, 1.0 / 120);
  }
}

TEST(GaitLoop, FullCycleNotHalfStrideNorDoubleCycle) {
  // 1.5 s: the half stride (0.75 s) lies inside the default search range [0.6, 2.0] s.
  WalkSpec w;
  w.period_s = 1.5;
  w.duration_s = 6;
  auto loop = make_gait_loop(synthetic_walk(w));
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_s, 1.5, 1.0 / 120);
  // 1.1 s with the search widened so that the half stride (0.55 s) is a candidate.
  w.period_s = 1.1;
  w.duration_s = 4.4;
  GaitLoopOptions low;
  low.min_period_s = 0.4;
  loop = make_gait_loop(synthetic_walk(w), low);
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_frames, 132, 1.0);
  // 0.7 s: two cycles (1.4 s) and three (2.1 s, with a wider range) are valleys as deep as one.
  w.period_s = 0.7;
  w.duration_s = 5;
  GaitLoopOptions wide;
  wide.min_period_s = 0.3;
  wide.max_period_s = 2.2;
  loop = make_gait_loop(synthetic_walk(w), wide);
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_s, 0.7, 1.0 / 120);
}

TEST(GaitLoop, SubFramePeriodAt30Hz) {
  WalkSpec w;
  w.frame_rate = 30;
  w.period_s = 1.05;  // 31.5 frames
  w.duration_s = 5;
  const auto loop = make_gait_loop(synthetic_walk(w));
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_frames, 31.5, 0.25);
  // Whole frames at uniform phase; the rate is set so that the period is exact.
  EXPECT_EQ(loop->loop.frame_count(), static_cast<int>(std::lround(loop->period_frames)));
  EXPECT_NEAR(loop->loop.frame_count() / loop->loop.frame_rate, loop->period_s, 1e-12);
}

TEST(GaitLoop, LoopIsSeamlessAndInPlace) {
  WalkSpec w;
  w.heading0 = 0.7;  // planted heading and progression
  w.speed = 1.4;
  const auto loop = make_gait_loop(synthetic_walk(w));
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  const Clip& c = loop->loop;
  EXPECT_LT(loop->seam_error, 0.3);
  EXPECT_NEAR(seam_error(c), loop->seam_error, 1e-12);
  EXPECT_NEAR(mean_root_heading(c), 0.0, 1e-9);
  double mx = 0, mz = 0, xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, yaw_min = 1e9, yaw_max = -1e9;
  for (const Pose& p : c.frames) {
    mx += p.root_translation.x(), mz += p.root_translation.z();
    xmin = std::min(xmin, p.root_translation.x()), xmax = std::max(xmax, p.root_translation.x());
    ymin = std::min(ymin, p.root_translation.y()), ymax = std::max(ymax, p.root_translation.y());
    const double yaw = heading_of(p.local_rotations[0]);
    yaw_min = std::min(yaw_min, yaw), yaw_max = std::max(yaw_max, yaw);
  }
  EXPECT_NEAR(mx / c.frame_count(), 0, 1e-9);
  EXPECT_NEAR(mz / c.frame_count(), 0, 1e-9);
  // Sway (±3 cm), bob (±2 cm) and pelvis yaw (±0.1 rad) stay.
  EXPECT_NEAR(xmax - xmin, 0.06, 0.004);
  EXPECT_NEAR(ymax - ymin, 0.04, 0.003);
  EXPECT_NEAR(yaw_max - yaw_min, 0.2, 0.01);
  // No forward progression left: the root's forward travel over the loop is below a centimetre.
  double zmin = 1e9, zmax = -1e9;
  for (const Pose& p : c.frames) zmin = std::min(zmin, p.root_translation.z()), zmax = std::max(zmax, p.root_translation.z());
  EXPECT_LT(zmax - zmin, 0.01);
}

TEST(WalkInPlace, RemovesPlantedProgressionAndHeadingExactly) {
  // One exact cycle (132 frames) walking at 1.2 m/s with heading 2.0 rad, against the same
  // cycle in place facing +Z: equal poses after to_walk_in_place.
  WalkSpec moving, still;
  moving.heading0 = 2.0;
  moving.speed = 1.2;
  moving.duration_s = still.duration_s = 1.1;
  still.speed = 0;
  const Clip a = to_walk_in_place(synthetic_walk(moving));
  const Clip b = synthetic_walk(still);
  ASSERT_EQ(a.frame_count(), 132);
  double worst = 0;
  for (int f = 0; f < a.frame_count(); ++f) {
    const auto pa = forward_kinematics(a.skeleton, a.frames[f]).positions;
    const auto pb = forward_kinematics(b.skeleton, b.frames[f]).positions;
    for (size_t k = 0; k < pa.size(); ++k) worst = std::max(worst, (pa[k] - pb[k]).norm());
  }
  EXPECT_LT(worst, 1e-4);
  // Negative control: without the display frame the poses are metres apart.
  const Clip raw = synthetic_walk(moving);
  EXPECT_GT((forward_kinematics(raw.skeleton, raw.frames[100]).positions[0] -
             forward_kinematics(b.skeleton, b.frames[100]).positions[0]).norm(), 0.5);
  // The display frame of a display-frame loop is itself.
  const Clip again = to_walk_in_place(a);
  for (int f = 0; f < a.frame_count(); ++f)
    EXPECT_LT((again.frames[f].root_translation - a.frames[f].root_translation).norm(), 1e-9);
}

TEST(SeamError, PerfectLoopNearZeroBrokenLoopLarge) {
  WalkSpec w;
  w.speed = 0;
  w.duration_s = 1.1;  // exactly one cycle
  const Clip perfect = synthetic_walk(w);
  EXPECT_LT(seam_error(perfect), 0.1);
  w.duration_s = 0.8;  // cut mid-cycle: the wrap jumps
  EXPECT_GT(seam_error(synthetic_walk(w)), 5.0);
  // A loop that still walks forward jumps back one stride at the wrap.
  w.duration_s = 1.1;
  w.speed = 1.3;
  EXPECT_GT(seam_error(synthetic_walk(w)), 5.0);
  // One median step of discontinuity at the wrap scores about 1 (the first half of the loop
  // raised: the other jump, at mid-loop, is not at the wrap).
  Clip shifted = perfect;
  std::vector<double> steps;
  const auto P = global_positions(perfect);
  for (size_t f = 0; f + 1 < P.size(); ++f) {
    double s = 0;
    for (size_t k = 0; k < P[f].size(); ++k) s += (P[f + 1][k] - P[f][k]).norm();
    steps.push_back(s / P[f].size());
  }
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  for (int f = 0; f < shifted.frame_count() / 2; ++f) shifted.frames[f].root_translation.y() += steps[steps.size() / 2];
  EXPECT_NEAR(seam_error(shifted), 1.0, 0.25);
}

// A one-frame jerk inside a loop passes the seam bound; largest_jump finds it and where it is.
TEST(LoopJump, OneFrameJerkInsideTheLoopIsFound) {
  WalkSpec w;
  w.speed = 0;
  w.duration_s = 1.1;
  const Clip perfect = synthetic_walk(w);
  const LoopJump smooth = largest_jump(perfect);
  EXPECT_LT(smooth.ratio, 0.5);
  EXPECT_GE(smooth.ratio, seam_error(perfect));
  // The median step, to size the jerk in its units.
  const auto P = global_positions(perfect);
  std::vector<double> steps;
  for (size_t f = 0; f + 1 < P.size(); ++f) {
    double s = 0;
    for (size_t k = 0; k < P[f].size(); ++k) s += (P[f + 1][k] - P[f][k]).norm();
    steps.push_back(s / P[f].size());
  }
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double median = steps[steps.size() / 2];
  Clip jerk = perfect;
  jerk.frames[40].root_translation.x() += 3 * median;  // every joint 3 median steps aside, one frame
  EXPECT_LT(seam_error(jerk), 0.5);                     // the seam is untouched
  const LoopJump found = largest_jump(jerk);
  // Into the frame: 3 steps across, minus the half step the neighbour predicts back: about 4.5.
  EXPECT_NEAR(found.ratio, 4.5, 0.5);
  EXPECT_GT(found.ratio, kJumpWarning);
  EXPECT_TRUE(found.step == 39 || found.step == 40) << found.step;
  // At the seam: the same jerk on frame 0 shows in both measures.
  Clip at_seam = perfect;
  at_seam.frames[0].root_translation.x() += 3 * median;
  EXPECT_GT(largest_jump(at_seam).ratio, kJumpWarning);
  EXPECT_NEAR(largest_jump(at_seam).ratio, seam_error(at_seam), 0.5);
}

TEST(GaitLoop, PicksSteadyStretchOfStartStopTake) {
  // T-pose frame, 1 s standing, ramp up, 4 cycles, ramp down, 1 s standing.
  WalkSpec w;
  w.duration_s = 8.0;
  w.amplitude = [](double t) {
    if (t < 1.0) return 0.0;
    if (t < 1.5) return (t - 1.0) / 0.5;
    if (t < 6.3) return 1.0;
    if (t < 6.8) return (6.8 - t) / 0.5;
    return 0.0;
  };
  Clip c = synthetic_walk(w);
  for (size_t j = 0; j < c.frames[0].local_rotations.size(); ++j)
    c.frames[0].local_rotations[j] = j == 3 || j == 6 ? axis_angle(Vec3::UnitZ(), 1.5) : Quat::Identity();
  const auto loop = make_gait_loop(c);
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_s, 1.1, 1.0 / 120);
  EXPECT_GE(loop->stretch_first, 120);  // not the standing start
  EXPECT_LE(loop->stretch_last, 6.8 * 120);
  EXPECT_GE(loop->start_frame, loop->stretch_first);
  EXPECT_LT(loop->seam_error, 0.5);
  // Negative control: a hand-given range on the final stand holds no cycle.
  GaitLoopOptions stand;
  stand.first_frame = static_cast<int>(6.9 * 120);
  stand.last_frame = c.frame_count() - 1;
  EXPECT_FALSE(make_gait_loop(c, stand).ok());
}

TEST(GaitLoop, AvoidsTheTurn) {
  // 3.5 straight cycles, then a turn of one radian per cycle.
  WalkSpec w;
  w.duration_s = 7.7;
  const double turn_start = 3.85;
  w.turn = [=](double t) { return t < turn_start ? 0.0 : (t - turn_start) / 1.1; };
  const auto loop = make_gait_loop(synthetic_walk(w));
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_LE(loop->stretch_last, (turn_start + 0.55) * 120);
  EXPECT_LE(loop->start_frame + loop->period_frames, (turn_start + 0.1) * 120);
  EXPECT_LT(loop->seam_error, 0.5);
}

TEST(GaitLoop, HandGivenStretchIsUsed) {
  WalkSpec w;
  w.duration_s = 6.0;
  GaitLoopOptions o;
  o.first_frame = 200;
  o.last_frame = 500;
  const auto loop = make_gait_loop(synthetic_walk(w), o);
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_EQ(loop->stretch_first, 200);
  EXPECT_EQ(loop->stretch_last, 500);
  EXPECT_GE(loop->start_frame, 200);
  EXPECT_LE(loop->start_frame + loop->period_frames, 500);
  EXPECT_NEAR(loop->period_s, 1.1, 1.0 / 120);
}

TEST(GaitLoop, LoopsOneCyclePlusBlendWindowRefusesLess) {
  WalkSpec w;
  w.duration_s = 1.1 * 1.4;  // 1.4 cycles >= 1 + 0.25
  auto loop = make_gait_loop(synthetic_walk(w));
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  EXPECT_NEAR(loop->period_s, 1.1, 1.0 / 120);
  EXPECT_LT(loop->seam_error, 0.5);
  w.duration_s = 1.1 * 1.15;  // 1.15 cycles < 1.25
  loop = make_gait_loop(synthetic_walk(w));
  ASSERT_FALSE(loop.ok());
  EXPECT_NE(loop.error().message.find("cycle"), std::string::npos) << loop.error().to_string();
}

TEST(GaitLoop, RefusesStandingStillAndBadInput) {
  WalkSpec w;
  w.amplitude = [](double) { return 0.0; };
  Clip still = synthetic_walk(w);
  // Tiny marker jitter, so nothing is exactly zero.
  for (size_t f = 0; f < still.frames.size(); ++f) still.frames[f].root_translation.y() += 1e-4 * std::sin(0.37 * f * f);
  auto r = make_gait_loop(still);
  ASSERT_FALSE(r.ok());
  EXPECT_FALSE(r.error().message.empty());

  Clip empty;
  empty.skeleton = stick_skeleton();
  empty.frame_rate = 120;
  EXPECT_FALSE(make_gait_loop(empty).ok());
  Clip no_rate = synthetic_walk(WalkSpec{});
  no_rate.frame_rate = 0;
  EXPECT_FALSE(make_gait_loop(no_rate).ok());
  GaitLoopOptions bad;
  bad.blend_fraction = 1.5;
  EXPECT_FALSE(make_gait_loop(synthetic_walk(WalkSpec{}), bad).ok());
  GaitLoopOptions outside;
  outside.first_frame = 10;
  outside.last_frame = 100000;
  r = make_gait_loop(synthetic_walk(WalkSpec{}), outside);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find("frames 10..100000"), std::string::npos) << r.error().to_string();
}

// A slow walk (2.3 s cycle) was refused when the search stopped at 2.0 s.
TEST(GaitLoop, SlowWalkLoopsWithTheDefaultRange) {
  for (double period : {2.3, 2.9}) {
    WalkSpec w;
    w.period_s = period;
    w.speed = 0.5;
    w.duration_s = 3.5 * period;
    const auto loop = make_gait_loop(synthetic_walk(w));
    ASSERT_TRUE(loop.ok()) << period << ": " << loop.error().to_string();
    EXPECT_NEAR(loop->period_s, period, 1.0 / 120) << "full cycle, not one step";
  }
}

// A refusal names what the search found, so the user can widen period_range.
TEST(GaitLoop, RefusalOutsideTheRangeNamesWhatItFound) {
  WalkSpec w;
  w.period_s = 2.3;
  w.speed = 0.5;
  w.duration_s = 3.5 * 2.3;
  GaitLoopOptions narrow;
  narrow.max_period_s = 2.0;
  const auto loop = make_gait_loop(synthetic_walk(w), narrow);
  ASSERT_FALSE(loop.ok());
  const std::string msg = loop.error().message;
  std::printf("refused: %s\n", loop.error().to_string().c_str());
  EXPECT_NE(msg.find("between 0.60 and 2.00 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find(" m deep"), std::string::npos) << "names the valley's depth: " << msg;
  // The search saw the profile still falling at its end: the hint points at the real cycle.
  EXPECT_NE(msg.find("lowest at 2.00 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("widen period_range"), std::string::npos) << msg;
}

// A clip at an absurd frame rate (1e9 Hz) once sized the lag table by the rate and crashed.
TEST(GaitLoop, AbsurdFrameRateIsRefusedNotACrash) {
  Clip c = synthetic_walk(WalkSpec{});
  for (double rate : {1e9, 1e15}) {
    c.frame_rate = rate;
    const auto loop = make_gait_loop(c);
    ASSERT_FALSE(loop.ok()) << rate;
    EXPECT_NE(loop.error().message.find("cycle"), std::string::npos) << loop.error().to_string();
  }
}

// Frame numbers in messages follow the source file when the clip starts later in it.
TEST(GaitLoop, MessagesNumberFramesAsTheSourceFile) {
  WalkSpec w;
  w.duration_s = 1.1 * 1.15;
  GaitLoopOptions o;
  o.frame_number_base = 100;
  const auto loop = make_gait_loop(synthetic_walk(w), o);
  ASSERT_FALSE(loop.ok());
  const int n = static_cast<int>(std::lround(w.duration_s * 120));
  EXPECT_EQ(loop.error().where.rfind("frames 1", 0), 0u) << loop.error().to_string();
  EXPECT_NE(loop.error().where.find(".." + std::to_string(n - 1 + 100)), std::string::npos) << loop.error().to_string();
}

}  // namespace
}  // namespace plm

// ---- Real motion capture (the shared mocap folder) ----------------------------------------
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>

#include "stimuli/bvh_import.h"
#include "stimuli/joint_map.h"
#include "stimuli/motion_map.h"
#include "stimuli/retarget.h"

namespace plm {
namespace {

struct ManifestRow {
  std::string path, motion;
};

// path and motion (the first word of the 7th column) of every MANIFEST.csv row; the columns
// before the motion are never quoted.
std::vector<ManifestRow> manifest_rows() {
  std::vector<ManifestRow> rows;
  std::ifstream in(std::string(PLM_MOCAP_DIR) + "/MANIFEST.csv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream s(line);
    std::string c;
    for (int k = 0; k < 7 && std::getline(s, c, ','); ++k) cols.push_back(c);
    if (cols.size() < 7) continue;
    rows.push_back({cols[0], cols[6].substr(0, cols[6].find(' '))});
  }
  return rows;
}

bool is_straight_walk(const std::string& m) {
  return m == "walk" || m == "walk_slow" || m == "walk_brisk" || m == "walk_exaggerated_stride" ||
         m.rfind("walk_style_", 0) == 0;
}

// Import (skipping CMU's added T-pose, and 07_12's zero frame), retarget onto the mannequin.
Result<Clip> mannequin_clip(const std::string& rel) {
  const std::string path = std::string(PLM_MOCAP_DIR) + "/" + rel;
  BvhImportOptions o;
  if (rel.rfind("cmu-mb/", 0) == 0) o.first_frame = rel.find("07_12") != std::string::npos ? 2 : 1;
  auto bvh = import_bvh(path, o);
  if (!bvh) return bvh.error();
  auto map = detect_joint_map(bvh->clip.skeleton, path);
  if (!map) return map.error();
  return retarget_to_mannequin(bvh->clip, *map);
}

bool have_mocap() { return std::filesystem::exists(std::string(PLM_MOCAP_DIR) + "/MANIFEST.csv"); }

TEST(GaitLoopRealData, EveryStraightWalkLoops) {
  if (!have_mocap()) GTEST_SKIP() << "shared mocap folder not found at " << PLM_MOCAP_DIR;
  int walks = 0;
  std::printf("%-42s %9s %8s %10s %6s\n", "file", "period_s", "frames", "stretch", "seam");
  for (const ManifestRow& row : manifest_rows()) {
    if (!is_straight_walk(row.motion)) continue;
    ++walks;
    auto clip = mannequin_clip(row.path);
    ASSERT_TRUE(clip.ok()) << clip.error().to_string();
    auto loop = make_gait_loop(*clip);
    ASSERT_TRUE(loop.ok()) << row.path << ": " << loop.error().to_string();
    std::printf("%-42s %9.3f %8d %5d..%-4d %6.2f\n", row.path.c_str(), loop->period_s, loop->loop.frame_count(),
                loop->stretch_first, loop->stretch_last, loop->seam_error);
    EXPECT_GE(loop->period_s, 0.8) << row.path;
    EXPECT_LE(loop->period_s, 1.6) << row.path;
    EXPECT_LE(loop->seam_error, 2.0) << row.path;
    EXPECT_LE(seam_error(loop->loop), 2.0) << row.path;
    // Walk-in-place display frame: facing +Z on average, centred, no forward travel left
    // (the pelvis still rocks forward and back by a few centimetres within a cycle).
    EXPECT_NEAR(mean_root_heading(loop->loop), 0.0, 1e-9) << row.path;
    double zmin = 1e9, zmax = -1e9, mz = 0;
    for (const Pose& p : loop->loop.frames) {
      zmin = std::min(zmin, p.root_translation.z()), zmax = std::max(zmax, p.root_translation.z());
      mz += p.root_translation.z();
    }
    EXPECT_LT(zmax - zmin, 0.15) << row.path;
    EXPECT_NEAR(mz / loop->loop.frame_count(), 0.0, 1e-9) << row.path;
  }
  EXPECT_GE(walks, 20);
}

TEST(GaitLoopRealData, RunAndStartStopTakesLoopPlausiblyOrRefuseClearly) {
  if (!have_mocap()) GTEST_SKIP() << "shared mocap folder not found at " << PLM_MOCAP_DIR;
  for (const char* rel : {"cmu-mb/09_01.bvh", "cmu-max/131_01.bvh", "cmu-max/131_02.bvh",
                          "misc/bvh11_scaled_131_01.bvh", "cmu-mb/09_12.bvh", "cmu-mb/03_01.bvh"}) {
    auto clip = mannequin_clip(rel);
    ASSERT_TRUE(clip.ok()) << clip.error().to_string();
    auto loop = make_gait_loop(*clip);
    if (loop.ok()) {
      std::printf("%-32s looped: period %.3f s, stretch %d..%d, seam %.2f\n", rel, loop->period_s,
                  loop->stretch_first, loop->stretch_last, loop->seam_error);
      // 131_01's steady stretch is a slow walk: a clean valley at 2.1 s, the mirror-pose peak at half.
      EXPECT_GE(loop->period_s, 0.6) << rel;
      EXPECT_LE(loop->period_s, 3.0) << rel;
      EXPECT_LE(loop->seam_error, 2.0) << rel;
    } else {
      std::printf("%-32s refused: %s\n", rel, loop.error().to_string().c_str());
      EXPECT_GT(loop.error().message.size(), 20u) << rel;
    }
  }
}

TEST(GaitLoopRealData, TooShortRealWalkIsRefused) {
  if (!have_mocap()) GTEST_SKIP() << "shared mocap folder not found at " << PLM_MOCAP_DIR;
  auto clip = mannequin_clip("cmu-mb/07_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  ASSERT_TRUE(make_gait_loop(*clip).ok());
  clip->frames.resize(140);  // 1.08 cycles of 1.08 s
  auto loop = make_gait_loop(*clip);
  ASSERT_FALSE(loop.ok());
  EXPECT_NE(loop.error().message.find("cycle"), std::string::npos) << loop.error().to_string();
}

TEST(GaitLoopRealData, MotionMapOfCmuWalkHasValleysOnePeriodApart) {
  if (!have_mocap()) GTEST_SKIP() << "shared mocap folder not found at " << PLM_MOCAP_DIR;
  auto clip = mannequin_clip("cmu-mb/07_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  auto loop = make_gait_loop(*clip);
  ASSERT_TRUE(loop.ok()) << loop.error().to_string();
  const Eigen::MatrixXd M = motion_map(*clip, *clip);
  const int P = static_cast<int>(std::lround(loop->period_frames));
  double at_period = 0, at_half = 0;
  int n = 0;
  for (int i = 0; i + P < M.rows(); ++i, ++n) at_period += M(i, i + P), at_half += M(i, i + P / 2);
  EXPECT_LT(at_period / n, 0.3 * at_half / n);
  const std::string png = testing::TempDir() + "plm_07_01_motion_map.png";
  ASSERT_TRUE(write_motion_map_png(M, png, {loop->period_frames, {}}).ok());
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::remove(png.c_str());
}

}  // namespace
}  // namespace plm
