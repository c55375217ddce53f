#include "stimuli/input_file.h"
#include "stimuli/walk_check.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "stimuli/forward_kinematics.h"
#include "stimuli/mannequin.h"
#include "stimuli/sample_median.h"

namespace plm {

namespace {

using namespace mannequin_joint;

Vec3 horizontal(Vec3 v) {
  v.y() = 0;
  return v;
}

// Angle in degrees between two horizontal directions; 0 when either has no length.
double angle_deg(const Vec3& a, const Vec3& b) {
  if (a.norm() < 1e-9 || b.norm() < 1e-9) return 0.0;
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// Signed distance of the knee in front of the hip-ankle line, "front" being the toes' way.
double knee_bend(const GlobalPose& g, int thigh, int calf, int foot, int toe) {
  const Vec3 leg = g.positions[foot] - g.positions[thigh];
  if (leg.norm() < 1e-9) return 0.0;
  const Vec3 u = leg.normalized();
  const Vec3 k = g.positions[calf] - g.positions[thigh];
  const Vec3 perp = k - k.dot(u) * u;
  const Vec3 toes = horizontal(g.positions[toe] - g.positions[foot]);
  return toes.norm() < 1e-9 ? 0.0 : perp.dot(toes.normalized());
}

// Numbers in messages: fixed digits (stimuli/input_file.h).
using plm::fixed_digits;
std::string fmt(double v, int digits = 2) { return fixed_digits(v, digits); }

// Per-frame values whose medians make the measures.
struct Samples {
  std::vector<double> pelvis, head, ankle, feet, toe, twist, knee_l, knee_r;
};

void sample_frame(const Skeleton& m, const Pose& p, Samples& s) {
  const GlobalPose g = forward_kinematics(m, p);
  const Vec3 pelvis_at = g.positions[pelvis];
  // The retargeter and the generator put the floor at y = 0.
  s.pelvis.push_back(pelvis_at.y());
  s.head.push_back(g.positions[head].y() - pelvis_at.y());
  const Vec3 ankles = 0.5 * (g.positions[foot_l] + g.positions[foot_r]);
  s.ankle.push_back(pelvis_at.y() - ankles.y());
  s.feet.push_back(horizontal(ankles - pelvis_at).norm());
  const Vec3 facing = horizontal(g.rotations[pelvis] * Vec3::UnitZ());
  for (auto [f, t] : {std::pair{foot_l, toe_l}, std::pair{foot_r, toe_r}})
    s.toe.push_back(angle_deg(horizontal(g.positions[t] - g.positions[f]), facing));
  s.twist.push_back(angle_deg(horizontal(g.rotations[chest] * Vec3::UnitZ()), facing));
  s.knee_l.push_back(knee_bend(g, thigh_l, calf_l, foot_l, toe_l));
  s.knee_r.push_back(knee_bend(g, thigh_r, calf_r, foot_r, toe_r));
}

}  // namespace

WalkMeasures measure_walk(const Clip& clip) {
  Samples s;
  for (const Pose& p : clip.frames) sample_frame(clip.skeleton, p, s);
  WalkMeasures w;
  w.pelvis_height = upper_median(s.pelvis);
  w.head_rise = upper_median(s.head);
  w.ankle_drop = upper_median(s.ankle);
  w.feet_offset = upper_median(s.feet);
  w.toe_angle = upper_median(s.toe);
  w.chest_twist = upper_median(s.twist);
  w.knee_bend[0] = upper_median(s.knee_l);
  w.knee_bend[1] = upper_median(s.knee_r);
  return w;
}

namespace {

// The standing mannequin's values of the measures the bounds scale.
struct Standing {
  double pelvis_height, head_rise, ankle_drop;
};

Standing standing() {
  Clip c;
  c.skeleton = mannequin_skeleton();
  c.frames.push_back(Pose{Vec3(0, mannequin_pelvis_height(), 0), std::vector<Quat>(count, Quat::Identity())});
  const WalkMeasures m = measure_walk(c);
  return {m.pelvis_height, m.head_rise, m.ankle_drop};
}

// Thresholds, as fractions of the standing mannequin where they are lengths. The real walks
// of the shared set measure at worst: pelvis 0.88 m, head 0.55 m above it, ankles 0.70 m
// below it and 0.20 m beside it, toes 22 and chest 18 degrees off the facing, knees 0.03 m
// forward; a wrong up axis or a left/right swap lands far beyond every bound.
constexpr double kMinLeg = 0.40, kMaxLeg = 1.30;   // hip to ankle: a small child to a very tall adult, metres
constexpr double kMinPelvis = 0.5, kMaxPelvis = 1.2;  // pelvis height / standing height
constexpr double kMinHead = 0.5;                   // head rise / standing: trunk within 60 degrees of vertical
constexpr double kMinAnkles = 0.5;                 // ankle drop / standing: the legs hang under the pelvis
constexpr double kMaxFeetOffset = 0.5;             // ankles beside the pelvis / leg length
constexpr double kMaxToeAngle = 60;                // degrees: toe-out and pelvis yaw stay far below
constexpr double kMaxChestTwist = 60;              // degrees: pelvis and thorax counter-rotate by ~10
constexpr double kMinKneeBend = -0.03;             // metres: a knee 3 cm behind the hip-ankle line is inverted

const char* up_name(UpAxis up) { return up == UpAxis::z ? "Z" : "Y"; }
const char* other_up(UpAxis up) { return up == UpAxis::z ? "y" : "z"; }

// "the up axis is probably wrong (read as Y up; try up z)"
std::string up_hint(const WalkContext& c) {
  return std::string("the up axis is probably wrong (read as ") + up_name(c.up) + " up; try up " + other_up(c.up) + ")";
}

// The built-in unit that makes the source legs closest to an adult's 0.85 m.
LengthUnit likely_unit(double leg_in_file_units) {
  LengthUnit best = LengthUnit::metres;
  for (LengthUnit u : {LengthUnit::metres, LengthUnit::centimetres, LengthUnit::inches, LengthUnit::cmu})
    // Compared on a log scale: a factor too long is as wrong as a factor too short.
    if (std::abs(std::log(leg_in_file_units * metres_per_unit(u) / 0.85)) <
        std::abs(std::log(leg_in_file_units * metres_per_unit(best) / 0.85)))
      best = u;
  return best;
}

std::optional<std::string> check_units(const WalkContext& c) {
  if (!(c.source_leg_m > 0) || (c.source_leg_m >= kMinLeg && c.source_leg_m <= kMaxLeg)) return std::nullopt;
  const double scale = metres_per_unit(c.units);
  const LengthUnit u = likely_unit(c.source_leg_m / scale);
  return "the legs are " + fmt(c.source_leg_m, 3) + " m long (hip to ankle, read in " + to_string(c.units) +
         (c.units_given ? ", as given" : ", as detected") + "), no human's (" + fmt(kMinLeg) + " to " + fmt(kMaxLeg) +
         " m): the units are probably wrong (try units " + to_string(u) + ")";
}

// Lying, upside down or not standing on the legs: the up axis, or legs mapped to other joints.
std::optional<std::string> check_upright(const WalkMeasures& m, const Standing& rest, const WalkContext& c) {
  if (m.pelvis_height < kMinPelvis * rest.pelvis_height || m.pelvis_height > kMaxPelvis * rest.pelvis_height)
    return "the pelvis is " + fmt(m.pelvis_height) + " m above the floor (median over frames; standing: " +
           fmt(rest.pelvis_height) + " m, walking: " + fmt(kMinPelvis * rest.pelvis_height) + " to " +
           fmt(kMaxPelvis * rest.pelvis_height) + " m): the figure lies or floats; " + up_hint(c);
  if (m.head_rise < kMinHead * rest.head_rise)
    return "the head is " + fmt(m.head_rise) + " m above the pelvis (median over frames; upright: " +
           fmt(rest.head_rise) + " m, at least " + fmt(kMinHead * rest.head_rise) + " m): the figure is " +
           (m.head_rise < 0 ? "upside down; " : "not upright; ") + up_hint(c);
  if (m.ankle_drop < kMinAnkles * rest.ankle_drop)
    return "the ankles are " + fmt(m.ankle_drop) + " m below the pelvis (median over frames; standing: " +
           fmt(rest.ankle_drop) + " m, at least " + fmt(kMinAnkles * rest.ankle_drop) +
           " m): the legs do not hang under the body; " + up_hint(c) + " or the joint map (" + c.convention +
           ") names other joints as the legs";
  if (m.feet_offset > kMaxFeetOffset * mannequin_leg_length())
    return "the ankles are " + fmt(m.feet_offset) + " m beside the pelvis horizontally (median over frames; walking: under " +
           fmt(kMaxFeetOffset * mannequin_leg_length()) + " m): the feet are not under the body; the joint map (" +
           c.convention + ") probably names other joints as the legs";
  return std::nullopt;
}

// A map that swaps left and right: the pelvis frame (built from the hips) faces backwards.
std::optional<std::string> check_sides(const WalkMeasures& m, const WalkContext& c) {
  const std::string map = c.convention == "custom" ? "in the joint map" : "in the file's joint names (" + c.convention + ")";
  if (m.toe_angle > kMaxToeAngle)
    return "the toes point " + fmt(m.toe_angle, 0) + " degrees away from the pelvis's facing (median over frames; walking: under " +
           fmt(kMaxToeAngle, 0) + "): left and right legs are probably swapped " + map +
           " (thigh_l, calf_l, foot_l and toe_l must name the left leg)";
  if (m.chest_twist > kMaxChestTwist)
    return "the chest faces " + fmt(m.chest_twist, 0) + " degrees away from the pelvis (median over frames; walking: under " +
           fmt(kMaxChestTwist, 0) + "): left and right arms are probably swapped " + map +
           " (clavicle_l, upperarm_l, forearm_l and hand_l must name the left arm)";
  for (int side = 0; side < 2; ++side)
    if (m.knee_bend[side] < kMinKneeBend)
      return std::string("the ") + (side == 0 ? "left" : "right") + " knee bends backwards (median " +
             fmt(-m.knee_bend[side], 3) + " m behind the hip-ankle line; walking: in front): the leg is inverted; " +
             "check which joint the joint map (" + c.convention + ") takes as " + (side == 0 ? "calf_l" : "calf_r") +
             ", or the rig's knee rotations";
  return std::nullopt;
}

}  // namespace

Status check_walk_plausibility(const Clip& clip, const WalkContext& c) {
  if (clip.frames.empty()) return InputError{"", "", "no frames to check"};
  static const Standing rest = standing();
  const WalkMeasures m = measure_walk(clip);
  for (const auto& problem : {check_units(c), check_upright(m, rest, c), check_sides(m, c)})
    if (problem) return InputError{"", "", *problem};
  return Ok{};
}

}  // namespace plm
