#pragma once
// Motion maps (the paper's Figure 1): the frame-to-frame distance of two clips.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

// Frame-to-frame distance of two clips on the same skeleton: M(i,j) = distance of frame i of a
// and frame j of b, here the mean over joints of the Euclidean distance of global joint positions
// after removing each frame's root horizontal position and heading (metres).
//   returns  #a.frames by #b.frames, metres (all zero when the joint counts differ: no
//            joint-to-joint correspondence)
Eigen::MatrixXd motion_map(const Clip& a, const Clip& b);

// The per-frame features the map compares: global joint positions with the frame's root
// horizontal position and heading removed.
//   returns  3·#J by #F, metres; column f holds joint k at rows 3k..3k+2
Eigen::MatrixXd pose_features(const Clip& clip);

// Distance of two feature columns: mean over the #J joints of the Euclidean distance, metres.
double feature_distance(const Eigen::MatrixXd& A, Eigen::Index i, const Eigen::MatrixXd& B, Eigen::Index j);

// Lines drawn over a motion map, in frames.
struct MotionMapLines {
  std::optional<double> period_frames;        // blue: diagonal one period off the main diagonal
  std::optional<double> blend_offset_frames;  // red: the best blending line j = i + offset
};

// An 8-bit RGB picture, row-major, top row first, #rgb = 3·width·height.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

// The picture write_motion_map_png writes: the map through colormap() from its minimum (dark)
// to its maximum, each frame pair a square of `scale` pixels (scale = max(1, 512 / longest side),
// so 30 Hz clips stay readable), the lines one pixel wide.
RgbImage render_motion_map(const Eigen::MatrixXd& map, const MotionMapLines& lines = {});

// Writes the map as a PNG (dark = similar), one pixel per frame pair (row i = frame i of a,
// top row first), optionally with the detected period (blue) and the best blending line (red).
Status write_motion_map_png(const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines = {});

}  // namespace plm
