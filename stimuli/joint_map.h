#pragma once
// Which joint of a source skeleton drives which mannequin joint.
#include <array>
#include <string>

#include "stimuli/mannequin.h"
#include "stimuli/result.h"
#include "stimuli/skeleton.h"

namespace plm {

// Maps mannequin joints (by mannequin_joint index) to a source skeleton's joints.
struct JointMap {
  std::string convention;                            // "cmu-mb", "cmu-daz", "cmu-max", "bandai", "mixamo", or "custom"
  std::array<int, mannequin_joint::count> source{};  // source joint index per mannequin joint, -1 if absent
};

// Detects one of the built-in conventions from the joint names, or an error naming the file.
// A convention is accepted when the skeleton has all its essential joints (pelvis, head, and
// per side upper arm, forearm, hand, thigh, calf, foot); its optional joints (spine, chest,
// neck, clavicles, toes) may be absent (-1). Among accepted ones the most joints found wins.
// Names quoted in errors are escaped with printable() (bvh_import.h).
Result<JointMap> detect_joint_map(const Skeleton& source, const std::string& name_for_errors);

// A lab's own map: JSON {"pelvis": "Hips", "thigh_l": "LeftUpLeg", ...}; errors name the key.
Result<JointMap> load_joint_map(const std::string& json_path, const Skeleton& source);

// Same as load_joint_map on JSON text already in memory; `name` is used in errors.
Result<JointMap> parse_joint_map(const std::string& json_text, const std::string& name,
                                 const Skeleton& source);

}  // namespace plm
