#include "stimuli/joint_map.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "stimuli/bvh_import.h"
#include "stimuli/json_reader.h"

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

// Joints a built-in convention must find to be trusted: the required ones, the head and both
// arms from the shoulder joint down. The rest (spine, chest, neck, clavicles, toes) are
// optional: rigs often have one spine joint, no neck, no collar bones or no toes.
bool essential(int j) {
  using namespace mannequin_joint;
  return required(j) || j == head || j == upperarm_l || j == forearm_l || j == hand_l || j == upperarm_r ||
         j == forearm_r || j == hand_r;
}

// A name from a file, as a message may quote it: non-printable bytes escaped, at most 60 bytes.
std::string shown(const std::string& name) {
  return printable(name.substr(0, 60)) + (name.size() > 60 ? "..." : "");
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

// A convention matched against the skeleton: the map, how many of its names were found, and
// the essential names it lacks.
struct Match {
  JointMap map;
  int found = 0;
  std::string missing_essential;
};

Match match_convention(const Convention& c, const Skeleton& source) {
  const bool mixamo = std::string(c.name) == "mixamo";
  Match m;
  m.map.convention = c.name;
  m.map.source.fill(-1);
  for (int j = 0; j < mannequin_joint::count; ++j) {
    if (c.joints[j][0] == '\0') continue;
    m.map.source[j] = find_joint(source, c.joints[j], mixamo);
    if (m.map.source[j] >= 0) ++m.found;
    else if (essential(j)) m.missing_essential += (m.missing_essential.empty() ? "" : ", ") + std::string(c.joints[j]);
  }
  return m;
}

}  // namespace

// The convention that finds every essential joint and the most joints overall (the first
// listed on a tie); its optional joints that the skeleton lacks stay absent (-1).
Result<JointMap> detect_joint_map(const Skeleton& source, const std::string& name_for_errors) {
  std::optional<Match> best, closest;
  for (const Convention& c : kConventions) {
    Match m = match_convention(c, source);
    if (m.missing_essential.empty() && (!best || m.found > best->found)) best = m;
    if (!closest || m.found > closest->found) closest = std::move(m);
  }
  if (best) return best->map;
  std::string names;
  for (int j = 0; j < std::min(source.joint_count(), 6); ++j) names += (j ? ", " : "") + shown(source.names[j]);
  return InputError{name_for_errors, "",
                    "joint names (" + names + (source.joint_count() > 6 ? ", ..." : "") +
                        ") match no built-in convention; closest is " + closest->map.convention + " (missing " +
                        closest->missing_essential + "); give a JSON joint map"};
}

Result<JointMap> parse_joint_map(const std::string& json_text, const std::string& name, const Skeleton& source) {
  auto parsed = parse_json_text(json_text, name);
  if (!parsed) return parsed.error();
  const nlohmann::json& j = *parsed;
  if (!j.is_object()) return InputError{name, "", "a joint map must be a JSON object {\"pelvis\": \"Hips\", ...}"};
  JointMap map;
  map.convention = "custom";
  map.source.fill(-1);
  const Skeleton& m = mannequin_skeleton();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const auto mj = m.find(key);
    if (!mj) return InputError{name, "key " + shown(key), "unknown mannequin joint (expected pelvis, spine, ..., toe_r)"};
    if (it.value().is_null()) continue;  // explicitly absent
    if (!it.value().is_string()) return InputError{name, "key " + key, "value must be a source joint name"};
    const std::string src = it.value().get<std::string>();
    const auto sj = source.find(src);
    if (!sj) return InputError{name, "key " + key, "source joint '" + shown(src) + "' is not in the skeleton"};
    map.source[*mj] = *sj;
  }
  for (int k = 0; k < mannequin_joint::count; ++k)
    if (required(k) && map.source[k] < 0)
      return InputError{name, "key " + m.names[k], "missing (the root and both legs are required)"};
  return map;
}

Result<JointMap> load_joint_map(const std::string& json_path, const Skeleton& source) {
  // A joint map is a few hundred bytes; 1 MiB is generous.
  auto text = read_input_file(json_path, "joint map file", 1 << 20);
  if (!text) return text.error();
  return parse_joint_map(*text, json_path, source);
}

}  // namespace plm
