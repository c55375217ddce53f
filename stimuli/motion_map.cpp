#include "stimuli/motion_map.h"

#include <algorithm>
#include <cmath>

#include "stimuli/forward_kinematics.h"
#include "stimuli/png.h"

namespace plm {
namespace {

// Global joint positions of every frame in the frame's own root-centred,
// heading-free frame: column f holds joint k at rows 3k..3k+2.
Eigen::MatrixXd normalized_positions(const Clip& clip) {
  const int n = clip.frame_count();
  const int J = clip.skeleton.joint_count();
  Eigen::MatrixXd P(3 * J, n);
  for (int f = 0; f < n; ++f) {
    const GlobalPose g = forward_kinematics(clip.skeleton, clip.frames[f]);
    // Undo the root's horizontal position and its yaw, so the map compares
    // postures, not where or which way the walker is.
    const Vec3 root = g.positions[0];
    const Quat unyaw = axis_angle(Vec3::UnitY(), -heading_of(g.rotations[0]));
    for (int k = 0; k < J; ++k) {
      Vec3 p = g.positions[k] - Vec3(root.x(), 0.0, root.z());
      P.block<3, 1>(3 * k, f) = unyaw * p;
    }
  }
  return P;
}

}  // namespace

Eigen::MatrixXd motion_map(const Clip& a, const Clip& b) {
  const Eigen::MatrixXd A = normalized_positions(a);
  const Eigen::MatrixXd B = normalized_positions(b);
  const int J = a.skeleton.joint_count();
  Eigen::MatrixXd M(A.cols(), B.cols());
  if (J == 0 || J != b.skeleton.joint_count()) return Eigen::MatrixXd::Zero(A.cols(), B.cols());
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    for (Eigen::Index i = 0; i < A.cols(); ++i) {
      double s = 0.0;
      for (int k = 0; k < J; ++k) s += (A.block<3, 1>(3 * k, i) - B.block<3, 1>(3 * k, j)).norm();
      M(i, j) = s / J;
    }
  }
  return M;
}

Status write_motion_map_png(const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines) {
  const int rows = static_cast<int>(map.rows()), cols = static_cast<int>(map.cols());
  if (rows == 0 || cols == 0) return InputError{path, "", "motion map is empty"};
  if (!map.allFinite()) return InputError{path, "", "motion map holds non-finite values"};
  // Small maps (30 Hz clips) are enlarged by whole pixels so they stay readable.
  const int scale = std::max(1, 512 / std::max(rows, cols));
  const int w = cols * scale, h = rows * scale;
  const double lo = map.minCoeff(), hi = map.maxCoeff();
  const double range = hi > lo ? hi - lo : 1.0;
  std::vector<unsigned char> rgb(3ull * w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto c = colormap((map(y / scale, x / scale) - lo) / range);
      std::copy(c.begin(), c.end(), rgb.begin() + 3 * (static_cast<size_t>(y) * w + x));
    }
  // Draws j = i + offset (in frames) as a one-pixel-wide line per image row.
  auto draw = [&](double offset, std::array<unsigned char, 3> colour) {
    for (int y = 0; y < h; ++y) {
      const double i = (y + 0.5) / scale;
      const int x = static_cast<int>(std::floor((i + offset) * scale));
      if (x < 0 || x >= w) continue;
      std::copy(colour.begin(), colour.end(), rgb.begin() + 3 * (static_cast<size_t>(y) * w + x));
    }
  };
  if (lines.period_frames) {
    draw(*lines.period_frames, {40, 90, 255});
    draw(-*lines.period_frames, {40, 90, 255});
  }
  if (lines.blend_offset_frames) draw(*lines.blend_offset_frames, {255, 40, 40});
  return write_png_rgb(path, w, h, rgb);
}

}  // namespace plm
