#include "stimuli/mannequin.h"

namespace plm {

namespace {

Skeleton build_mannequin() {
  using namespace mannequin_joint;
  Skeleton s;
  auto add = [&](const char* name, int parent, Vec3 offset, Vec3 end = Vec3::Zero()) {
    s.names.push_back(name);
    s.parents.push_back(parent);
    s.offsets.push_back(offset);
    s.end_offsets.push_back(end);
  };
  // Segment lengths after standard anthropometric tables for an adult of
  // about 1.76 m (Winter's segment-length fractions of stature).
  add("pelvis", -1, Vec3(0, 0, 0));
  add("spine", pelvis, Vec3(0, 0.10, 0));
  add("chest", spine, Vec3(0, 0.15, 0));
  add("neck", chest, Vec3(0, 0.22, 0));
  add("head", neck, Vec3(0, 0.10, 0), Vec3(0, 0.21, 0));
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;  // left is +X
    const bool left = side == 0;
    add(left ? "clavicle_l" : "clavicle_r", chest, Vec3(0.02 * x, 0.19, 0));
    add(left ? "upperarm_l" : "upperarm_r", left ? clavicle_l : clavicle_r, Vec3(0.16 * x, 0, 0));
    add(left ? "forearm_l" : "forearm_r", left ? upperarm_l : upperarm_r, Vec3(0, -0.29, 0));
    add(left ? "hand_l" : "hand_r", left ? forearm_l : forearm_r, Vec3(0, -0.25, 0), Vec3(0, -0.18, 0));
  }
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const bool left = side == 0;
    add(left ? "thigh_l" : "thigh_r", pelvis, Vec3(0.09 * x, -0.06, 0));
    add(left ? "calf_l" : "calf_r", left ? thigh_l : thigh_r, Vec3(0, -0.43, 0));
    add(left ? "foot_l" : "foot_r", left ? calf_l : calf_r, Vec3(0, -0.42, 0));
    add(left ? "toe_l" : "toe_r", left ? foot_l : foot_r, Vec3(0, -0.06, 0.13), Vec3(0, 0, 0.06));
  }
  return s;
}

WeightGroups build_groups() {
  using namespace mannequin_joint;
  WeightGroups g;
  g.names = {"head", "pelvis", "clavicle", "upperarm", "forearm", "hand", "thigh", "calf", "toe"};
  g.joints = {{head}, {pelvis}, {clavicle_l, clavicle_r}, {upperarm_l, upperarm_r},
              {forearm_l, forearm_r}, {hand_l, hand_r}, {thigh_l, thigh_r},
              {calf_l, calf_r}, {toe_l, toe_r}};
  return g;
}

}  // namespace

const Skeleton& mannequin_skeleton() {
  static const Skeleton s = build_mannequin();
  return s;
}

// Ankle 0.08 m above the floor: ball of the foot (toe joint) 0.02 m above it.
double mannequin_pelvis_height() { return 0.06 + 0.43 + 0.42 + 0.08; }

double mannequin_leg_length() { return 0.43 + 0.42; }

const WeightGroups& mannequin_weight_groups() {
  static const WeightGroups g = build_groups();
  return g;
}

}  // namespace plm
