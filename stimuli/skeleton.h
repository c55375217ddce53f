#pragma once
// A joint hierarchy: names, parents and rest offsets (metres once imported).
#include <optional>
#include <string>
#include <vector>

#include "stimuli/quaternion.h"

namespace plm {

struct Skeleton {
  std::vector<std::string> names;  // #J, unique
  std::vector<int> parents;        // #J, parents[j] < j, -1 for the root (joint 0)
  std::vector<Vec3> offsets;       // #J, bone origin relative to the parent, metres
  // End sites (BVH "End Site"): tip of a leaf bone, relative to its joint.
  // Zero where the joint has no end site.
  std::vector<Vec3> end_offsets;   // #J

  int joint_count() const { return static_cast<int>(names.size()); }
  std::optional<int> find(const std::string& name) const;
  std::vector<int> children(int joint) const;
  // Checks ordering, sizes and uniqueness; returns a message or empty string.
  std::string validate() const;
};

// One pose: root translation and parent-relative rotations of every joint.
struct Pose {
  Vec3 root_translation = Vec3::Zero();  // metres, world frame
  std::vector<Quat> local_rotations;     // #J, unit quaternions
};

}  // namespace plm
