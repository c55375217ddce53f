#pragma once
// The neutral wooden mannequin every walker is shown on (DESIGN: Y up, metres,
// facing +Z, so the figure's left is +X). Rest pose (all rotations identity):
// standing straight, arms hanging at the sides, feet pointing forward.
#include <string>
#include <vector>

#include "stimuli/skeleton.h"

namespace plm {

// Joint names, in hierarchy order (parents first).
namespace mannequin_joint {
enum : int {
  pelvis, spine, chest, neck, head,
  clavicle_l, upperarm_l, forearm_l, hand_l,
  clavicle_r, upperarm_r, forearm_r, hand_r,
  thigh_l, calf_l, foot_l, toe_l,
  thigh_r, calf_r, foot_r, toe_r,
  count
};
}

// The mannequin skeleton: proportions of an average adult (about 1.76 m tall).
const Skeleton& mannequin_skeleton();

// Height of the pelvis (root) above the floor in the rest pose, metres.
double mannequin_pelvis_height();
// Hip-to-ankle length of one leg, metres; root trajectories are scaled by the
// ratio of this to the source's leg length.
double mannequin_leg_length();

// Weight groups: the paper's nine (its Figure 6); left and right share one
// weight. Grouping is data so a lab can add spine or foot.
struct WeightGroups {
  std::vector<std::string> names;         // #G
  std::vector<std::vector<int>> joints;   // #G lists of joint indices
  int group_count() const { return static_cast<int>(names.size()); }
};

// head, pelvis, clavicle, upperarm, forearm, hand, thigh, calf, toe.
const WeightGroups& mannequin_weight_groups();

}  // namespace plm
