#pragma once
// What plm-stimuli prints and draws about a stimulus set: the info table and
// the motion-map figure (the paper's Figure 1) of walkers or BVH takes.
#include <string>
#include <vector>

#include "stimuli/bvh_import.h"
#include "stimuli/clip.h"
#include "stimuli/gait_loop.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

// The set's name and hash, then one row per walker: id, label, period (s),
// frames, frame rate, seam error, and the largest frame-to-frame jump of the
// loop over its median step with the loop frame it starts at (largest_jump in
// gait_loop.h). Ends with a newline.
std::string format_stimulus_set_info(const StimulusSet& set);

// One warning per walker whose largest jump exceeds kJumpWarning (a glitch of
// the source inside the loop or at its seam): "FILE:walker W01: warning: ...".
std::vector<InputError> stimulus_set_warnings(const StimulusSet& set, const std::string& file);

// How a BVH take named on the command line is read: the manifest's import
// options (units, up, first_frame, last_frame, joint_map, period_range).
struct TakeOptions {
  BvhImportOptions bvh;
  std::string joint_map_path;  // JSON joint map; "" = detect the convention from the names
  GaitLoopOptions gait;        // period range; frame_number_base follows bvh.first_frame
};

// The same options as text, as a command line gives them.
struct TakeOptionText {
  std::string units = "auto";        // auto, m, cm, in, cmu (or their long names)
  std::string up = "y";              // y or z
  int first_frame = 0, last_frame = -1;
  std::string joint_map;
  std::vector<double> period_range;  // empty or {lo, hi} seconds
};

// Checks and converts; errors name the option ("--units: unknown units 'ft' ...").
Result<TakeOptions> parse_take_options(const TakeOptionText& text);

// Most frames per side a motion map draws (a map is frames² values: 5000
// frames are 200 MB of distances and a 25-megapixel picture).
inline constexpr int kMaxMotionMapFrames = 5000;

// A clip for a motion map: `what` is a walker id of `set` (the loop played
// twice, so the period valleys show) or, when it names an existing file, a BVH
// take imported with `options` and retargeted onto the mannequin (the same
// checks as bake). `set` may be null when `what` is a file. A take longer than
// kMaxMotionMapFrames is refused with a hint to give a frame range.
Result<Clip> motion_map_clip(const std::string& what, const StimulusSet* set, const TakeOptions& options = {});

// Writes the motion map of `a` against itself (with the detected period line
// when one is found, searched with `gait`) or of `a` against `b` (with the best
// blending line: the diagonal offset of lowest mean distance) as a PNG.
// `description` receives a one-line summary (size, period or offset).
Status write_motion_map_figure(const Clip& a, const Clip* b, const std::string& png_path,
                               std::string* description = nullptr, const GaitLoopOptions& gait = {});

}  // namespace plm
