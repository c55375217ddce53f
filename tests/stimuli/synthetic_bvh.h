#pragma once
// A small synthetic BVH walk for tests: the procedural walker (a few cycles,
// travelling forward) written as BVH text on a CMU MotionBuilder-named
// skeleton in centimetres, Y up. Options drop or rename joints, or write the
// file Z up, so tests can feed the importer exactly the broken input they mean.
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"

namespace plm::testing_bvh {

struct SyntheticBvhOptions {
  int cycles = 4;                          // gait cycles written
  double frame_rate = 60;                  // frames per second
  double speed = 1.3;                      // forward travel, m/s (+Z)
  bool z_up = false;                       // write the file Z up (Y-up content turned (x,y,z) -> (x,-z,y))
  bool drop_toes = false;                  // no toe joints: the feet end in End Sites
  bool invert_knees = false;               // knee rotations inverted: the knees bend backwards
  std::map<std::string, std::string> rename;  // cmu-mb name -> name written
};

// The cmu-mb name of each mannequin joint, in mannequin order.
inline const std::vector<std::string>& cmu_mb_names() {
  static const std::vector<std::string> n = {
      "Hips",          "Spine",     "Spine1",      "Neck",      "Head",        "LeftShoulder", "LeftArm",
      "LeftForeArm",   "LeftHand",  "RightShoulder", "RightArm", "RightForeArm", "RightHand",   "LeftUpLeg",
      "LeftLeg",       "LeftFoot",  "LeftToeBase", "RightUpLeg", "RightLeg",    "RightFoot",    "RightToeBase"};
  return n;
}

namespace detail {

inline bool is_toe(int j) { return j == mannequin_joint::toe_l || j == mannequin_joint::toe_r; }

// Y-up vector as the file writes it.
inline Vec3 out_axis(const Vec3& v, bool z_up) { return z_up ? Vec3(v.x(), -v.z(), v.y()) : v; }

inline void write_joint(std::ostringstream& o, const Skeleton& s, int j, int depth, const SyntheticBvhOptions& opt) {
  const std::string pad(depth * 2, ' ');
  std::string name = cmu_mb_names()[j];
  if (auto it = opt.rename.find(name); it != opt.rename.end()) name = it->second;
  const Vec3 off = out_axis(s.offsets[j] * 100.0, opt.z_up);
  o << pad << (j == 0 ? "ROOT " : "JOINT ") << name << "\n" << pad << "{\n";
  o << pad << "  OFFSET " << off.x() << " " << off.y() << " " << off.z() << "\n";
  o << pad << "  CHANNELS " << (j == 0 ? "6 Xposition Yposition Zposition " : "3 ")
    << "Zrotation Xrotation Yrotation\n";
  bool child = false;
  for (int c : s.children(j)) {
    if (opt.drop_toes && is_toe(c)) continue;
    write_joint(o, s, c, depth + 1, opt);
    child = true;
  }
  Vec3 end = s.end_offsets[j];
  if (!child && end.norm() == 0 && opt.drop_toes && !s.children(j).empty()) end = s.offsets[s.children(j)[0]];
  if (!child) {
    const Vec3 e = out_axis(end * 100.0, opt.z_up);
    o << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET " << e.x() << " " << e.y() << " " << e.z()
      << "\n" << pad << "  }\n";
  }
  o << pad << "}\n";
}

// Z, X, Y Euler angles in degrees with R = Rz·Rx·Ry (the channel order written).
inline Vec3 zxy_degrees(const Quat& q) {
  const Vec3 a = q.toRotationMatrix().eulerAngles(2, 0, 1);
  return a * (180.0 / M_PI);
}

}  // namespace detail

inline std::string synthetic_walk_bvh(const SyntheticBvhOptions& opt = {}) {
  const Clip loop = generate_gait_loop(GaitStyle{}, opt.frame_rate);
  const Skeleton& s = loop.skeleton;
  std::ostringstream o;
  o.precision(9);
  o << "HIERARCHY\n";
  detail::write_joint(o, s, 0, 0, opt);
  const int n = loop.frame_count() * opt.cycles;
  o << "MOTION\nFrames: " << n << "\nFrame Time: " << 1.0 / opt.frame_rate << "\n";
  const Quat to_file = opt.z_up ? Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX())) : Quat::Identity();
  for (int f = 0; f < n; ++f) {
    const Pose& p = loop.frames[f % loop.frame_count()];
    const Vec3 t = detail::out_axis((p.root_translation + Vec3(0, 0, opt.speed * f / opt.frame_rate)) * 100.0, opt.z_up);
    o << t.x() << " " << t.y() << " " << t.z();
    for (int j = 0; j < s.joint_count(); ++j) {
      if (opt.drop_toes && detail::is_toe(j)) continue;
      const bool knee = j == mannequin_joint::calf_l || j == mannequin_joint::calf_r;
      const Quat q = opt.invert_knees && knee ? p.local_rotations[j].conjugate() : p.local_rotations[j];
      const Vec3 a = detail::zxy_degrees(opt.z_up ? Quat(to_file * q * to_file.conjugate()) : q);
      o << " " << a.x() << " " << a.y() << " " << a.z();
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace plm::testing_bvh
