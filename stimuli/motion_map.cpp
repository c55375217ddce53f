#include "stimuli/motion_map.h"

#include <algorithm>
#include <cmath>

#include "stimuli/forward_kinematics.h"
#include "stimuli/png.h"

namespace plm {
Eigen::MatrixXd pose_features(const Clip& clip) {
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

double feature_distance(const Eigen::MatrixXd& A, Eigen::Index i, const Eigen::MatrixXd& B, Eigen::Index j) {
  const Eigen::Index J = A.rows() / 3;
  if (J == 0) return 0.0;
  const double* a = A.col(i).data();
  const double* b = B.col(j).data();
  double s = 0.0;
  for (Eigen::Index k = 0; k < 3 * J; k += 3) {
    const double dx = a[k] - b[k], dy = a[k + 1] - b[k + 1], dz = a[k + 2] - b[k + 2];
    s += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return s / static_cast<double>(J);
}

Eigen::MatrixXd motion_map(const Clip& a, const Clip& b) {
  const Eigen::MatrixXd A = pose_features(a);
  const Eigen::MatrixXd B = pose_features(b);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(A.cols(), B.cols());
  // Different skeletons have no joint-to-joint correspondence: nothing to compare.
  if (A.rows() == 0 || A.rows() != B.rows()) return M;
  for (Eigen::Index j = 0; j < B.cols(); ++j)
    for (Eigen::Index i = 0; i < A.cols(); ++i) M(i, j) = feature_distance(A, i, B, j);
  return M;
}

namespace {

MotionMapWriter& installed_writer() {
  static MotionMapWriter writer;
  return writer;
}

}  // namespace

void set_motion_map_writer(MotionMapWriter writer) { installed_writer() = std::move(writer); }

Status write_motion_map_png(const Eigen::MatrixXd& map, const std::string& path, const MotionMapLines& lines) {
  if (map.size() == 0) return InputError{path, "", "motion map is empty"};
  if (!map.allFinite()) return InputError{path, "", "motion map holds non-finite values"};
  if (installed_writer()) return installed_writer()(map, path, lines);
  const double lo = map.minCoeff(), hi = map.maxCoeff();
  const double range = hi > lo ? hi - lo : 1.0;
  const int w = static_cast<int>(map.cols()), h = static_cast<int>(map.rows());
  std::vector<unsigned char> rgb(3ull * w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k)
        rgb[3 * (static_cast<size_t>(y) * w + x) + k] = static_cast<unsigned char>(std::lround(255 * (map(y, x) - lo) / range));
  return write_png_rgb(path, w, h, rgb);
}

}  // namespace plm
