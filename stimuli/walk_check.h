#pragma once
// Plausibility of a take retargeted onto the mannequin: a wrong up axis, wrong
// units or a joint map with left and right swapped all retarget "fine" but
// give a figure lying on the floor or walking backwards. These checks refuse
// such a result with a message naming the likely cause and the option to fix.
// Thresholds and what real walks measure: docs/bvh-import.md "Plausibility".
#include <string>

#include "stimuli/bvh_import.h"
#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

// What a retargeted take looks like, as medians over its frames (robust to a
// few glitched frames, a stumble or a turn). Metres and degrees.
struct WalkMeasures {
  double pelvis_height = 0;     // pelvis above the floor (the floor: lowest foot point, as retargeted)
  double head_rise = 0;         // head joint above the pelvis (standing: 0.57)
  double ankle_drop = 0;        // pelvis above the mean of the two ankles (standing: 0.91)
  double feet_offset = 0;       // horizontal distance of the ankles' midpoint from the pelvis
  double toe_angle = 0;         // angle between each foot's heel-to-toe direction and the pelvis's facing
  double chest_twist = 0;       // angle between the chest's and the pelvis's facing
  double knee_bend[2] = {0, 0};  // knee in front of the hip-ankle line, towards the toes (left, right); < 0: backwards
};

// Measures a clip on mannequin_skeleton(). At least one frame.
WalkMeasures measure_walk(const Clip& mannequin_clip);

// How the take was read, so a refusal can name the option to change.
struct WalkContext {
  UpAxis up = UpAxis::y;                  // up axis the file was read with
  LengthUnit units = LengthUnit::metres;  // units used (given or detected)
  bool units_given = false;               // false: detected automatically
  double source_leg_m = 0;                // source hip-to-ankle length in metres; 0 = not checked
  std::string convention;                 // joint map used ("cmu-mb", "custom", ...)
};

// Refuses a retargeted take that is no upright human walking forward: legs of a
// non-human length (units), the pelvis not at a standing height or the head not
// above it (up axis), the ankles not under the pelvis, the toes pointing away
// from the pelvis's facing (left and right legs swapped), the chest turned away
// from the pelvis (arms swapped), a knee bending backwards (inverted leg).
// Errors have no file; the caller adds it.
Status check_walk_plausibility(const Clip& mannequin_clip, const WalkContext& context);

}  // namespace plm
