#include "stimuli/retarget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>

#include "stimuli/forward_kinematics.h"
#include "stimuli/sample_median.h"

namespace plm {

namespace {

using namespace mannequin_joint;

constexpr double kTiny = 1e-6;  // metres: shorter vectors carry no direction

// The rotation whose columns are an orthonormal frame built from a primary
// and a secondary direction: (left, up, forward) for the pelvis and chest.
Quat frame_from(const Vec3& left, const Vec3& up, bool left_primary) {
  Eigen::Matrix3d m;
  if (left_primary) {
    const Vec3 x = left.normalized();
    const Vec3 y = (up - up.dot(x) * x).normalized();
    m << x, y, x.cross(y);
  } else {
    const Vec3 y = up.normalized();
    const Vec3 x = (left - left.dot(y) * y).normalized();
    m << x, y, x.cross(y);
  }
  return Quat(m).normalized();
}

// Eyes (Daz's leftEye/rightEye under head) point forward, not along the head.
bool is_eye(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return n.find("eye") != std::string::npos;
}

// Tip of a source joint's bone when the mannequin child has no mapped
// counterpart: its End Site, else the mean of its children that are not at
// its own origin (eyes skipped), else nothing (returns false).
bool source_tip(const Skeleton& s, const GlobalPose& g, int j, Vec3& tip) {
  if (s.end_offsets[j].norm() > kTiny) {
    tip = g.positions[j] + g.rotations[j] * s.end_offsets[j];
    return true;
  }
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int c = j + 1; c < s.joint_count(); ++c) {
    if (s.parents[c] != j || is_eye(s.names[c])) continue;
    if (s.offsets[c].norm() > kTiny) {
      sum += g.positions[c];
      ++n;
    } else if (Vec3 t; source_tip(s, g, c, t)) {  // zero-length helper joint: look past it
      sum += t;
      ++n;
    }
  }
  if (n == 0) return false;
  tip = sum / n;
  return true;
}

struct Frames {
  // Inputs of the pelvis and chest frames: (left, up) vectors.
  Vec3 pelvis_left, pelvis_up, chest_left, chest_up;
};

// Position of the first mapped joint among `joints`; the pelvis if none is.
Vec3 mapped(const JointMap& map, const GlobalPose& g, std::initializer_list<int> joints) {
  for (int j : joints)
    if (map.source[j] >= 0) return g.positions[map.source[j]];
  return g.positions[map.source[pelvis]];
}

Frames frame_vectors(const JointMap& map, const GlobalPose& g) {
  Frames f;
  f.pelvis_left = g.positions[map.source[thigh_l]] - g.positions[map.source[thigh_r]];
  // A rig without spine joints (optional in a map) takes the pelvis's up from the head.
  f.pelvis_up = mapped(map, g, {chest, spine, neck, head}) - g.positions[map.source[pelvis]];
  // A source without a trunk: the pelvis stays upright.
  if (f.pelvis_up.norm() < kTiny) f.pelvis_up = Vec3::UnitY();
  f.chest_up = mapped(map, g, {neck, head}) - mapped(map, g, {spine});
  f.chest_left = mapped(map, g, {upperarm_l, clavicle_l}) - mapped(map, g, {upperarm_r, clavicle_r});
  return f;
}

// The mannequin joint whose position ends bone j (its single bone child), or
// -1 for a leaf (head, hand, toe) whose tip is the end offset.
int bone_child(int j) {
  switch (j) {
    case spine: return chest;
    case neck: return head;
    case clavicle_l: return upperarm_l;
    case upperarm_l: return forearm_l;
    case forearm_l: return hand_l;
    case clavicle_r: return upperarm_r;
    case upperarm_r: return forearm_r;
    case forearm_r: return hand_r;
    case thigh_l: return calf_l;
    case calf_l: return foot_l;
    case foot_l: return toe_l;
    case thigh_r: return calf_r;
    case calf_r: return foot_r;
    case foot_r: return toe_r;
    default: return -1;
  }
}

// Source bone vector of mannequin joint j (tip minus origin), false if the
// source has no direction for it.
bool source_bone(const Skeleton& s, const JointMap& map, const GlobalPose& g, int j, Vec3& dir) {
  const int sj = map.source[j];
  if (sj < 0) return false;
  const int c = bone_child(j);
  Vec3 tip;
  if (c >= 0 && map.source[c] >= 0) tip = g.positions[map.source[c]];
  else if (!source_tip(s, g, sj, tip)) return false;
  dir = tip - g.positions[sj];
  return dir.norm() > kTiny;
}

// Leg length (hip to ankle along the chain) of a rest pose, averaged over both sides;
// idx gives the skeleton's joint per mannequin joint.
double leg_length(const GlobalPose& g, const std::array<int, count>& idx) {
  double sum = 0;
  for (auto [t, c, f] : {std::array<int, 3>{thigh_l, calf_l, foot_l}, std::array<int, 3>{thigh_r, calf_r, foot_r}})
    sum += (g.positions[idx[c]] - g.positions[idx[t]]).norm() + (g.positions[idx[f]] - g.positions[idx[c]]).norm();
  return sum / 2;
}

}  // namespace

double source_leg_length(const Skeleton& s, const JointMap& map) {
  for (int j : {thigh_l, calf_l, foot_l, thigh_r, calf_r, foot_r})
    if (map.source[j] < 0 || map.source[j] >= s.joint_count()) return 0.0;
  Pose rest;
  rest.local_rotations.assign(s.joint_count(), Quat::Identity());
  return leg_length(forward_kinematics(s, rest), map.source);
}

// Steps, per frame:
//  1. FK of the source frame and (once) of the source rest pose.
//  2. Pelvis and chest: full orientation frames from (left, up) vectors —
//     pelvis: hip-to-hip and pelvis-to-chest; chest: shoulder-to-shoulder and
//     spine-to-neck — the same construction on the mannequin's rest pose
//     gives the rest frame, and global = source frame · rest frame⁻¹.
//  3. Every other mapped bone: start from the source joint's rotation since
//     its rest pose, G_s(f)·G_s(rest)⁻¹, times the minimal rotation taking the
//     mannequin's rest bone direction onto the source's rest bone direction
//     (that keeps the source's twist), then swing the result so the bone
//     points exactly along the source bone of this frame (global frame).
//  4. A mapped leaf without a tip (Daz's head has only eyes below it) turns
//     with the source joint, aligned as its parent bone; unmapped joints
//     (Daz has no toe) follow their parent.
//  5. Local rotations = parent global⁻¹ · global; hemisphere-continuous.
//  6. Root: source pelvis position × (mannequin leg / source leg); height
//     shifted so the median over frames of the lowest foot point sits at the
//     mannequin's rest value (0.02 m), so feet meet the floor whatever the
//     source's floor level or rest pose.
Result<Clip> retarget_to_mannequin(const Clip& source, const JointMap& map) {
  const Skeleton& s = source.skeleton;
  const Skeleton& m = mannequin_skeleton();
  const int sn = s.joint_count();
  for (int j = 0; j < count; ++j)
    if (map.source[j] >= sn) return InputError{"", "", "joint map refers to joint " + std::to_string(map.source[j]) + " beyond the skeleton"};
  for (int j : {pelvis, thigh_l, calf_l, foot_l, thigh_r, calf_r, foot_r})
    if (map.source[j] < 0) return InputError{"", "", "joint map lacks " + m.names[j] + " (the root and both legs are required)"};
  if (source.frames.empty()) return InputError{"", "", "source clip has no frames"};

  // Rest poses: identity rotations at the origin.
  Pose srest;
  srest.local_rotations.assign(sn, Quat::Identity());
  const GlobalPose gsr = forward_kinematics(s, srest);
  Pose mrest;
  mrest.local_rotations.assign(count, Quat::Identity());
  const GlobalPose gmr = forward_kinematics(m, mrest);

  std::array<int, count> identity_map;
  for (int j = 0; j < count; ++j) identity_map[j] = j;
  const double source_leg = leg_length(gsr, map.source);
  if (!(source_leg > kTiny)) return InputError{"", "", "source legs have zero length"};
  const double k = mannequin_leg_length() / source_leg;

  // Mannequin rest frames and bone directions.
  JointMap self;
  self.source = identity_map;
  const Frames mf = frame_vectors(self, gmr);
  const Quat pelvis_rest = frame_from(mf.pelvis_left, mf.pelvis_up, true);
  const Quat chest_rest = frame_from(mf.chest_left, mf.chest_up, false);
  std::array<Vec3, count> mdir;
  std::array<Quat, count> align;  // mannequin rest bone -> source rest bone
  std::array<bool, count> has_bone{};
  for (int j = 0; j < count; ++j) {
    const int c = bone_child(j);
    mdir[j] = (c >= 0 ? m.offsets[c] : m.end_offsets[j]).normalized();
    Vec3 sdir;
    has_bone[j] = j != pelvis && j != chest && source_bone(s, map, gsr, j, sdir);
    align[j] = has_bone[j] ? rotation_between(mdir[j], sdir.normalized()) : Quat::Identity();
  }
  const bool chest_frame = map.source[chest] >= 0 && map.source[upperarm_l] >= 0 && map.source[upperarm_r] >= 0 &&
                           (map.source[neck] >= 0 || map.source[head] >= 0);

  Clip out;
  out.skeleton = m;
  out.frame_rate = source.frame_rate;
  out.frames.resize(source.frames.size());
  std::vector<double> lowest(source.frames.size());
  std::array<Quat, count> g;
  for (size_t f = 0; f < source.frames.size(); ++f) {
    const Pose& sp = source.frames[f];
    if (static_cast<int>(sp.local_rotations.size()) != sn)
      return InputError{"", "frame " + std::to_string(f), "pose has the wrong number of rotations"};
    const GlobalPose gs = forward_kinematics(s, sp);
    const Frames sf = frame_vectors(map, gs);
    for (int j = 0; j < count; ++j) {
      const int p = m.parents[j];
      const Quat parent = p >= 0 ? g[p] : Quat::Identity();
      if (j == pelvis) {
        g[j] = (frame_from(sf.pelvis_left, sf.pelvis_up, true) * pelvis_rest.conjugate()).normalized();
      } else if (j == chest && chest_frame) {
        g[j] = (frame_from(sf.chest_left, sf.chest_up, false) * chest_rest.conjugate()).normalized();
      } else if (has_bone[j]) {
        const int sj = map.source[j];
        // The source's own rotation since rest carries the twist ...
        Quat q = gs.rotations[sj] * gsr.rotations[sj].conjugate() * align[j];
        // ... and a final swing makes the direction exact.
        Vec3 target;
        if (source_bone(s, map, gs, j, target)) q = rotation_between(q * mdir[j], target.normalized()) * q;
        g[j] = q.normalized();
      } else if (map.source[j] >= 0 && p >= 0 && has_bone[p]) {
        // A mapped leaf with no tip (Daz's head): its rotation since rest,
        // aligned as its parent bone is.
        const int sj = map.source[j];
        g[j] = (gs.rotations[sj] * gsr.rotations[sj].conjugate() * align[p]).normalized();
      } else {
        g[j] = parent;
      }
    }
    Pose& op = out.frames[f];
    op.local_rotations.resize(count);
    for (int j = 0; j < count; ++j) {
      const int p = m.parents[j];
      op.local_rotations[j] = p >= 0 ? (g[p].conjugate() * g[j]).normalized() : g[j];
    }
    op.root_translation = gs.positions[map.source[pelvis]] * k;
    const GlobalPose gm = forward_kinematics(m, op);
    double low = std::min({gm.positions[foot_l].y(), gm.positions[foot_r].y(), gm.positions[toe_l].y(),
                           gm.positions[toe_r].y()});
    for (int t : {toe_l, toe_r}) low = std::min(low, (gm.positions[t] + gm.rotations[t] * m.end_offsets[t]).y());
    lowest[f] = low;
  }
  // Floor: the lowest foot point rests at its standing height most of the time.
  const double rest_low = mannequin_pelvis_height() +
                          std::min({gmr.positions[foot_l].y(), gmr.positions[toe_l].y(),
                                    (gmr.positions[toe_l] + m.end_offsets[toe_l]).y()});
  const double lift = rest_low - upper_median(lowest);
  for (Pose& p : out.frames) p.root_translation.y() += lift;
  for (int j = 0; j < count; ++j) {
    std::vector<Quat> track(out.frames.size());
    for (size_t f = 0; f < track.size(); ++f) track[f] = out.frames[f].local_rotations[j];
    make_hemisphere_continuous(track);
    for (size_t f = 0; f < track.size(); ++f) out.frames[f].local_rotations[j] = track[f];
  }
  return out;
}

}  // namespace plm
