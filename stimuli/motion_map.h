#pragma once
// Motion maps (the paper's Figure 1): the frame-to-frame distance of two clips.
#include <functional>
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

// Writes a motion-map figure: the map, its path and its lines. The tools
// install one from the plotting module (plot/motion_map_figure.h: frame axes,
// a colour bar in metres, the lines, SVG + PDF + PNG); this runtime library
// draws no figures itself.
using MotionMapWriter = std::function<Status(const Eigen::MatrixXd&, const std::string&, const MotionMapLines&)>;

// Installs the writer write_motion_map_png uses (an empty one restores the plain PNG).
void set_motion_map_writer(MotionMapWriter writer);

// Writes the map through the installed writer; without one, as a plain
// greyscale PNG, one pixel per frame pair (row i = frame i of a, top row
// first), black = the map's minimum, white = its maximum, lines not drawn.
// Refuses an empty map or one with non-finite values.
Status write_motion_map_png(const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines = {});

}  // namespace plm
