#include "serve/stimulus_payload.h"

#include <cstdint>
#include <cstring>
#include <map>

#include "stimuli/base64.h"
#include "stimuli/forward_kinematics.h"

namespace plm::serve {
namespace {

// Capsule radius (metres) of the bone that starts at a joint, by its name:
// roughly the lab mannequin's segment thickness.
double bone_radius(const std::string& joint) {
  static const std::map<std::string, double> r{
      {"pelvis", 0.085}, {"spine", 0.095}, {"chest", 0.10}, {"neck", 0.045}, {"head", 0.095},
      {"clavicle", 0.04}, {"upperarm", 0.045}, {"forearm", 0.038}, {"hand", 0.035},
      {"thigh", 0.068}, {"calf", 0.05}, {"foot", 0.042}, {"toe", 0.032}};
  const std::string base = joint.size() > 2 && joint[joint.size() - 2] == '_' ? joint.substr(0, joint.size() - 2) : joint;
  auto it = r.find(base);
  return it == r.end() ? 0.04 : it->second;
}

// The points drawn: every joint, then the end site of every joint that has one.
struct Points {
  std::vector<std::string> names;
  std::vector<int> end_of;  // per point: the joint whose end site it is, -1 for joints
};

Points points_of(const Skeleton& s) {
  Points p;
  for (int j = 0; j < s.joint_count(); ++j) {
    p.names.push_back(s.names[j]);
    p.end_of.push_back(-1);
  }
  for (int j = 0; j < s.joint_count(); ++j)
    if (s.end_offsets[j].norm() > 1e-9) {
      p.names.push_back(s.names[j] + "_end");
      p.end_of.push_back(j);
    }
  return p;
}

nlohmann::json capsules_of(const Skeleton& s, const Points& p) {
  nlohmann::json c = nlohmann::json::array();
  // A bone from a joint's origin to each child's origin, and to its end site.
  for (int j = 1; j < s.joint_count(); ++j) c.push_back({s.parents[j], j, bone_radius(s.names[s.parents[j]])});
  for (size_t i = 0; i < p.end_of.size(); ++i)
    if (p.end_of[i] >= 0) c.push_back({p.end_of[i], int(i), bone_radius(s.names[p.end_of[i]])});
  return c;
}

std::string packed_positions(const Clip& loop, const Points& p) {
  std::vector<float> v;
  v.reserve(loop.frames.size() * p.names.size() * 3);
  for (const Pose& pose : loop.frames) {
    const GlobalPose g = forward_kinematics(loop.skeleton, pose);
    for (size_t i = 0; i < p.names.size(); ++i) {
      const int j = p.end_of[i] < 0 ? int(i) : p.end_of[i];
      Vec3 x = g.positions[j];
      if (p.end_of[i] >= 0) x += g.rotations[j] * loop.skeleton.end_offsets[j];
      for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(x[k]));
    }
  }
  // Little-endian on the hosts plm builds for (x86-64, arm64), as Float32Array reads it.
  std::string bytes(v.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), v.data(), bytes.size());
  return base64_encode(bytes);
}

nlohmann::json rgb(const experiment::Rgb& c) { return {c[0], c[1], c[2]}; }

}  // namespace

nlohmann::json stimulus_payload(const StimulusSet& set, const experiment::StudyConfig& config) {
  nlohmann::json j;
  j["set"] = set.name;
  j["hash"] = set.hash;
  if (set.walkers.empty()) return j;
  const Skeleton& s = set.walkers.front().loop.skeleton;
  const Points p = points_of(s);
  j["points"] = p.names.size();
  j["point_names"] = p.names;
  j["capsules"] = capsules_of(s, p);
  j["walkers"] = nlohmann::json::array();
  for (const Walker& w : set.walkers)
    j["walkers"].push_back({{"id", w.id},
                            {"label", w.label},
                            {"frame_rate", w.loop.frame_rate},
                            {"frames", w.loop.frame_count()},
                            {"positions", packed_positions(w.loop, p)}});
  const auto& cam = config.camera;
  j["camera"] = {{"distance_m", cam.distance_m}, {"height_m", cam.height_m}, {"target_height_m", cam.target_height_m},
                 {"fov_deg", cam.fov_deg}, {"yaw_deg", cam.yaw_deg}};
  const auto& col = config.colours;
  j["colours"] = {{"background", rgb(col.background)}, {"selection", rgb(col.selection)}, {"text", rgb(col.text)},
                  {"floor", rgb(col.floor)}, {"wood", rgb(col.wood)}};
  return j;
}

}  // namespace plm::serve
