#pragma once
// Forward kinematics: global joint positions and rotations of a pose.
#include <vector>

#include "stimuli/clip.h"

namespace plm {

struct GlobalPose {
  std::vector<Vec3> positions;  // #J bone origins, metres, world frame
  std::vector<Quat> rotations;  // #J global rotations
};

// Global transform of joint j = parent global ∘ (offset, local rotation);
// the root is placed at offsets[0] + root_translation.
GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose);
// The same for the joints `joints` marks (#J flags; a marked joint's parent
// must be marked too): those get the values above, the others position zero
// and the identity rotation.
GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose, const std::vector<char>& joints);

// Global positions of every frame, #F by #J.
std::vector<std::vector<Vec3>> global_positions(const Clip& clip);

}  // namespace plm
