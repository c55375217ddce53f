#pragma once
// Gait loops (the paper's section 3): period detection from the motion map, choice of the
// steadiest stretch, blending two periods into a seamless loop, and the walk-in-place frame.
#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

struct GaitLoopOptions {
  int first_frame = -1, last_frame = -1;  // hand-given steady stretch (manifest option); -1 = detect automatically
  double blend_fraction = 0.25;           // blend window as a fraction of the period
  // Messages number frames as the source file does: clip frame i is file frame i + frame_number_base
  // (a BVH imported from first_frame = 1 has base 1). Results stay in clip frames.
  int frame_number_base = 0;
  // Gait-cycle search range: brisk (0.6 s) to very slow (3.0 s) human walking.
  double min_period_s = 0.6, max_period_s = 3.0;
};

struct GaitLoop {
  Clip loop;             // one gait cycle on the input skeleton, walk-in-place display frame, loop.frames[n] == frame 0
  double period_s = 0;   // gait cycle (two steps), seconds, sub-frame accurate
  double period_frames = 0;
  int start_frame = 0;   // in the input clip
  int stretch_first = 0, stretch_last = 0;  // the steady stretch used
  double seam_error = 0; // pose jump at the wrap / median frame-to-frame change within the loop
};

// Detects the period from the self-similarity map, picks the steadiest stretch, blends two periods into a
// seamless loop and moves it into the walk-in-place display frame (docs/definitions.md). Works on any skeleton
// (used on the retargeted mannequin clip). Refuses, with a clear message, a clip without one full cycle
// plus the blend window of steady walking. The loop holds round(period_frames) frames sampled at
// uniform phase; its frame_rate is set to frames / period_s (within half a frame per cycle of the
// clip's), so the played period is the detected one.
Result<GaitLoop> make_gait_loop(const Clip& clip, const GaitLoopOptions& options = {});

// The display frame alone: removes mean forward progression and mean heading of a looping clip;
// keeps lateral sway, vertical bob and pelvis yaw oscillation.
Clip to_walk_in_place(const Clip& loop);

// Pose jump at the wrap of a loop divided by the median frame-to-frame change.
// Both on global joint positions (FK, root included, mean over joints, metres); the jump is the
// step across the wrap (last frame -> frame 0) minus the mean of the two steps beside it, so a
// smooth loop scores ~0 and a discontinuity of one ordinary frame step scores 1. Fewer than 4
// frames: infinity. See docs/gait-loops.md for every step of the construction.
double seam_error(const Clip& loop);

// The largest pose jump between consecutive frames of a loop, the wrap included, measured as
// seam_error measures the wrap (step minus the mean of the steps beside it, over the median
// step), so a glitch of the source inside the loop (a one-frame jerk) shows as well as one at
// the seam: smooth loops score well below 1, a one-frame jerk of d metres about 1.5·d / median.
struct LoopJump {
  double ratio = 0;  // jump / median frame-to-frame change; >= seam_error(loop)
  int step = 0;      // the jump is from loop frame `step` to `step + 1` (the last step wraps to 0)
};
LoopJump largest_jump(const Clip& loop);

// Above this largest jump a loop probably holds a glitch of the source: `plm-stimuli info` warns.
inline constexpr double kJumpWarning = 3.0;

}  // namespace plm
