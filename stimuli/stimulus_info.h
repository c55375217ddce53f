#pragma once
// What plm-stimuli prints and draws about a stimulus set: the info table and
// the motion-map figure (the paper's Figure 1) of walkers or BVH takes.
#include <string>

#include "stimuli/clip.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

// The set's name and hash, then one row per walker: id, label, period (s),
// frames, frame rate and seam error. Ends with a newline.
std::string format_stimulus_set_info(const StimulusSet& set);

// A clip for a motion map: `what` is a walker id of `set` (the loop played
// twice, so the period valleys show) or, when it names an existing file, a BVH
// take imported (units detected, Y up) and retargeted onto the mannequin.
// `set` may be null when `what` is a file.
Result<Clip> motion_map_clip(const std::string& what, const StimulusSet* set);

// Writes the motion map of `a` against itself (with the detected period line
// when one is found) or of `a` against `b` (with the best blending line: the
// diagonal offset of lowest mean distance) as a PNG. `description` receives a
// one-line summary (size, period or offset).
Status write_motion_map_figure(const Clip& a, const Clip* b, const std::string& png_path,
                               std::string* description = nullptr);

}  // namespace plm
