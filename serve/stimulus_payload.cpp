#include "serve/stimulus_payload.h"

#include <cstring>

#include "experiment/mannequin_model.h"
#include "stimuli/base64.h"
#include "stimuli/forward_kinematics.h"

namespace plm::serve {
namespace {

constexpr int kPoseFloats = 7;  // position xyz, rotation wxyz

// Little-endian on the hosts plm builds for (x86-64, arm64), as the page's
// Float32Array and Uint32Array read it.
template <typename T>
std::string packed(const std::vector<T>& v) {
  std::string bytes(v.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), v.data(), bytes.size());
  return base64_encode(bytes);
}

std::string packed_poses(const Clip& loop) {
  std::vector<float> v;
  v.reserve(loop.frames.size() * size_t(loop.skeleton.joint_count()) * kPoseFloats);
  for (const Pose& pose : loop.frames) {
    const GlobalPose g = forward_kinematics(loop.skeleton, pose);
    for (int j = 0; j < loop.skeleton.joint_count(); ++j) {
      const Vec3& p = g.positions[size_t(j)];
      const Quat& q = g.rotations[size_t(j)];
      for (double x : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}) v.push_back(static_cast<float>(x));
    }
  }
  return packed(v);
}

nlohmann::json mesh_json(const UnitMesh& m) {
  return {{"vertices", packed(m.vertices)}, {"indices", packed(m.indices)}};
}

nlohmann::json mannequin_json(const Skeleton& s) {
  nlohmann::json segments = nlohmann::json::array(), blobs = nlohmann::json::array();
  for (const MannequinSegment& g : mannequin_segments()) segments.push_back({g.from, g.to, g.r0, g.r1, g.shade});
  for (const MannequinBlob& b : mannequin_blobs()) blobs.push_back({b.joint, b.cx, b.cy, b.cz, b.rx, b.ry, b.rz, b.shade});
  const MannequinMeshes& m = mannequin_meshes();
  const MannequinShaders sh = mannequin_shaders();
  const MannequinLight light;
  return {{"joints", s.joint_count()},
          {"joint_names", s.names},
          {"segments", segments},
          {"blobs", blobs},
          {"big_blobs", kMannequinBigBlobs},
          {"meshes",
           {{"sphere", mesh_json(m.sphere)}, {"ball", mesh_json(m.ball)}, {"cylinder", mesh_json(m.cylinder)},
            {"quad", mesh_json(m.quad)}}},
          {"shaders",
           {{"body_vertex", sh.body_vertex}, {"body_fragment", sh.body_fragment}, {"floor_vertex", sh.floor_vertex},
            {"floor_fragment", sh.floor_fragment}}},
          {"light",
           {{"key_colour", light.key_colour}, {"fill_colour", light.fill_colour}, {"sky", light.sky},
            {"ground", light.ground}, {"key_direction", light.key_direction},
            {"fill_direction", light.fill_direction}}}};
}

nlohmann::json rgb(const experiment::Rgb& c) { return {c[0], c[1], c[2]}; }

}  // namespace

nlohmann::json stimulus_payload(const StimulusSet& set, const experiment::StudyConfig& config) {
  nlohmann::json j;
  j["set"] = set.name;
  j["hash"] = set.hash;
  if (set.walkers.empty()) return j;
  j["mannequin"] = mannequin_json(set.walkers.front().loop.skeleton);
  j["walkers"] = nlohmann::json::array();
  for (const Walker& w : set.walkers)
    j["walkers"].push_back({{"id", w.id},
                            {"label", w.label},
                            {"frame_rate", w.loop.frame_rate},
                            {"frames", w.loop.frame_count()},
                            {"pose", packed_poses(w.loop)}});
  const auto& cam = config.camera;
  j["camera"] = {{"distance_m", cam.distance_m}, {"height_m", cam.height_m}, {"target_height_m", cam.target_height_m},
                 {"fov_deg", cam.fov_deg}, {"yaw_deg", cam.yaw_deg}};
  const auto& col = config.colours;
  j["colours"] = {{"background", rgb(col.background)}, {"selection", rgb(col.selection)}, {"text", rgb(col.text)},
                  {"floor", rgb(col.floor)}, {"wood", rgb(col.wood)}, {"wood_light", rgb(wood_light_of(col.wood))},
                  {"wood_dark", rgb(wood_dark_of(col.wood))}};
  return j;
}

}  // namespace plm::serve
