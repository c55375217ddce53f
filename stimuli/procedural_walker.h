#pragma once
// The procedural gait generator and the built-in set default21.
//
// A walker is a handful of Fourier harmonics per degree of freedom, fitted
// once to normative gait curves (hip flexion, the knee's double hump, ankle,
// toe, pelvis tilt/obliquity/rotation, trunk, shoulder and elbow swing), then
// shaped by a style vector. The loop is produced directly in the walk-in-place
// display frame (docs/definitions.md): no forward progression, facing +Z, lateral sway,
// vertical bob and pelvis yaw kept. The pelvis height is solved per frame so
// the lowest foot point rests on the floor.
#include <cstdint>
#include <string>
#include <vector>

#include "stimuli/clip.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

// Style of one procedural walker. Units: metres, radians, seconds, Hz.
struct GaitStyle {
  double cadence = 1.85;           // steps per second (two steps = one gait cycle)
  double stride = 1.0;             // scale of the hip flexion/extension excursion (1 = normative)
  double knee_flexion = 1.0;       // scale of the knee's swing-phase flexion (1 = normative)
  double arm_swing = 0.35;         // shoulder flexion/extension amplitude, radians
  double elbow_flexion = 0.35;     // mean elbow flexion, radians
  double arm_abduction = 0.10;     // arms held away from the body, radians
  double hip_sway = 0.025;         // lateral pelvis sway amplitude, metres
  double pelvis_rotation = 0.10;   // pelvis yaw amplitude, radians
  double pelvis_obliquity = 0.08;  // pelvis frontal tilt amplitude, radians
  double shoulder_sway = 0.08;     // thorax lateral roll and counter-rotation amplitude, radians
  double vertical_bob = 0.06;      // extra mid-stance plantarflexion (heel rise) that lifts the body, radians
  double trunk_lean = 0.05;        // forward lean of the trunk, radians

  std::vector<double> to_vector() const;  // in gait_style_names() order
  static GaitStyle from_vector(const std::vector<double>& v);  // v.size() == gait_style_names().size()
};

// Names of the style vector entries, in order (StimulusSet::style_names).
const std::vector<std::string>& gait_style_names();

// Frames of one gait cycle for a style: n = round(frame_rate / (cadence / 2))
// frames, sampled at phase k/n so the loop is seamless (frame n == frame 0).
// The played period is n / frame_rate seconds. Skeleton: the mannequin.
Clip generate_gait_loop(const GaitStyle& style, double frame_rate = 120.0);

// Lowest point of either foot (ankle, toe joint, toe end) above the floor, metres.
double lowest_foot_point(const Skeleton& skeleton, const Pose& pose);

// Styles of default21 with their ids and labels, drawn from a fixed seed.
struct WalkerDraw {
  std::string id;     // "M1".."M14", "F1".."F7"
  std::string label;  // "male" or "female"
  GaitStyle style;
  double ambiguity = 0.0;  // fraction moved toward the other group's mean
  double spread = 1.0;     // individual spread, as a fraction of the group's
};
std::vector<WalkerDraw> default21_styles(uint64_t seed);

// The seed default21 is drawn from.
inline constexpr uint64_t kDefault21Seed = 20110922;

bool is_builtin_set_name(const std::string& name);  // "default21"

// The built-in set: 21 walkers M1..M14, F1..F7, deterministic. Error for an
// unknown name.
Result<StimulusSet> builtin_stimulus_set(const std::string& name);

// Whether --stimuli names a built-in set: a built-in name with no file of
// that name (a file wins).
bool names_builtin_set(const std::string& path_or_builtin);

// Either a stimulus-set file, or the name of a built-in set ("default21")
// when no file of that name exists. What the tools accept for --stimuli.
Result<StimulusSet> open_stimulus_set(const std::string& path_or_builtin);

}  // namespace plm
