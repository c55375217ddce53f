#include "stimuli/joint_map.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace plm {

namespace {

// One built-in naming convention: the source name per mannequin joint, in
// mannequin_joint order ("" = the convention has no such joint).
struct Convention {
  const char* name;
  std::array<const char*, mannequin_joint::count> joints;
};

// Names checked against the files in the shared mocap folder (grep JOINT).
// Zero-length helper joints (CMU's LHipJoint, LowerBack, Neck) are skipped
// where a longer bone exists; the retargeter works on joint positions.
const Convention kConventions[] = {
    {"cmu-mb",
     {"Hips", "Spine", "Spine1", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
    {"cmu-daz",
     {"hip", "abdomen", "chest", "neck", "head",
      "lCollar", "lShldr", "lForeArm", "lHand",
      "rCollar", "rShldr", "rForeArm", "rHand",
      "lThigh", "lShin", "lFoot", "",
      "rThigh", "rShin", "rFoot", ""}},
    {"cmu-max",
     {"Hips", "Chest", "Chest2", "lowerneck", "Head",
      "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
      "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
      "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe",
      "RightHip", "RightKnee", "RightAnkle", "RightToe"}},
    {"bandai",
     {"Hips", "Spine", "Chest", "Neck", "Head",
      "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",
      "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R",
      "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L",
      "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}},
    // Mixamo names carry a "mixamorig:" prefix (sometimes "mixamorig1:" and
    // so on); they are matched after the last ':'.
    {"mixamo",
     {"Hips", "Spine", "Spine2", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
};

// Joints without which no walk can be retargeted: the root and both legs.
bool required(int j) {
  using namespace mannequin_joint;
  return j == pelvis || j == thigh_l || j == calf_l || j == foot_l || j == thigh_r || j == calf_r ||
         j == foot_r;
}

int find_joint(const Skeleton& s, const std::string& name, bool mixamo) {
  for (int j = 0; j < s.joint_count(); ++j) {
    const std::string& n = s.names[j];
    if (!mixamo) {
      if (n == name) return j;
      continue;
    }
    const size_t colon = n.rfind(':');
    if (colon == std::string::npos || n.compare(0, 9, "mixamorig") != 0) continue;
    if (n.compare(colon + 1, std::string::npos, name) == 0) return j;
  }
  return -1;
}

}  // namespace


Result<JointMap> detect_joint_map(const Skeleton& source, const std::string& name_for_errors) {
  std::string best_missing;
  int best_found = -1;
  for (const Convention& c : kConventions) {
    const bool mixamo = std::string(c.name) == "mixamo";
    JointMap map;
    map.convention = c.name;
    map.source.fill(-1);
    int found = 0;
    std::string missing;
    for (int j = 0; j < mannequin_joint::count; ++j) {
      if (c.joints[j][0] == '\0') continue;
      map.source[j] = find_joint(source, c.joints[j], mixamo);
      if (map.source[j] >= 0) ++found;
      else missing += (missing.empty() ? "" : ", ") + std::string(c.joints[j]);
    }
    if (missing.empty()) return map;
    if (found > best_found) {
      best_found = found;
      best_missing = std::string(c.name) + " (missing " + missing + ")";
    }
  }
  std::string names;
  for (int j = 0; j < std::min(source.joint_count(), 6); ++j) names += (j ? ", " : "") + source.names[j];
  return InputError{name_for_errors, "",
                    "joint names (" + names + (source.joint_count() > 6 ? ", ..." : "") +
                        ") match no built-in convention; closest is " + best_missing +
                        "; give a JSON joint map"};
}

Result<JointMap> parse_joint_map(const std::string& json_text, const std::string& name, const Skeleton& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    return InputError{name, "byte " + std::to_string(e.byte), "invalid JSON"};
  }
  if (!j.is_object()) return InputError{name, "", "a joint map must be a JSON object {\"pelvis\": \"Hips\", ...}"};
  JointMap map;
  map.convention = "custom";
  map.source.fill(-1);
  const Skeleton& m = mannequin_skeleton();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const auto mj = m.find(key);
    if (!mj) return InputError{name, "key " + key, "unknown mannequin joint (expected pelvis, spine, ..., toe_r)"};
    if (it.value().is_null()) continue;  // explicitly absent
    if (!it.value().is_string()) return InputError{name, "key " + key, "value must be a source joint name"};
    const std::string src = it.value().get<std::string>();
    const auto sj = source.find(src);
    if (!sj) return InputError{name, "key " + key, "source joint '" + src + "' is not in the skeleton"};
    map.source[*mj] = *sj;
  }
  for (int k = 0; k < mannequin_joint::count; ++k)
    if (required(k) && map.source[k] < 0)
      return InputError{name, "key " + m.names[k], "missing (the root and both legs are required)"};
  return map;
}

Result<JointMap> load_joint_map(const std::string& json_path, const Skeleton& source) {
  std::ifstream in(json_path, std::ios::binary);
  if (!in) return InputError{json_path, "", "cannot open file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_joint_map(ss.str(), json_path, source);
}

}  // namespace plm
