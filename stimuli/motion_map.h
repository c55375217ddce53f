#pragma once
// Motion maps (the paper's Figure 1): the frame-to-frame distance of two clips.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

// Frame-to-frame distance of two clips on the same skeleton: M(i,j) = distance of frame i of a
// and frame j of b, here the mean over joints of the Euclidean distance of global joint positions
// after removing each frame's root horizontal position and heading (metres).
//   returns  #a.frames by #b.frames, metres
Eigen::MatrixXd motion_map(const Clip& a, const Clip& b);

// Lines drawn over a motion map, in frames.
struct MotionMapLines {
  std::optional<double> period_frames;        // blue: diagonal one period off the main diagonal
  std::optional<double> blend_offset_frames;  // red: the best blending line j = i + offset
};

// Writes the map as a PNG (dark = similar), one pixel per frame pair (row i = frame i of a,
// top row first), optionally with the detected period (blue) and the best blending line (red).
Status write_motion_map_png(const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines = {});

}  // namespace plm
