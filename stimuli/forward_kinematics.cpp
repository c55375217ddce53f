#include "stimuli/forward_kinematics.h"

namespace plm {

namespace {

GlobalPose forward_kinematics_where(const Skeleton& skeleton, const Pose& pose, const std::vector<char>* joints) {
  const int n = skeleton.joint_count();
  GlobalPose g;
  g.positions.resize(n);
  g.rotations.resize(n);
  for (int j = 0; j < n; ++j) {
    if (joints && !(*joints)[j]) {
      g.positions[j] = Vec3::Zero();
      g.rotations[j] = Quat::Identity();
      continue;
    }
    const int p = skeleton.parents[j];
    if (p < 0) {
      g.positions[j] = skeleton.offsets[j] + pose.root_translation;
      g.rotations[j] = pose.local_rotations[j];
    } else {
      // Parents come first, so their global transform is already known.
      g.positions[j] = g.positions[p] + g.rotations[p] * skeleton.offsets[j];
      g.rotations[j] = (g.rotations[p] * pose.local_rotations[j]).normalized();
    }
  }
  return g;
}

}  // namespace

GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose) {
  return forward_kinematics_where(skeleton, pose, nullptr);
}

GlobalPose forward_kinematics(const Skeleton& skeleton, const Pose& pose, const std::vector<char>& joints) {
  return forward_kinematics_where(skeleton, pose, &joints);
}

std::vector<std::vector<Vec3>> global_positions(const Clip& clip) {
  std::vector<std::vector<Vec3>> out;
  out.reserve(clip.frames.size());
  for (const Pose& pose : clip.frames) out.push_back(forward_kinematics(clip.skeleton, pose).positions);
  return out;
}

}  // namespace plm
