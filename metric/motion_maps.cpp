#include "metric/motion_maps.h"

#include "metric/clip_alignment.h"
#include "metric/components.h"
#include "stimuli/png.h"

namespace plm {

Eigen::MatrixXd component_map(const WalkerFeatures& a, const WalkerFeatures& b, Component component,
                              const std::vector<int>& joints) {
  const int n = a.samples, m = b.samples;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, m);
  if (n == 0 || m == 0) return M;
  std::vector<double> x(a.rotations[0].size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      joint_differences(component, a, i, b, j, x.data());
      for (int k : joints) M(i, j) += x[k];
    }
  return M;
}

Status write_component_map_png(const Eigen::MatrixXd& map, const std::string& path, int zoom) {
  const int n = static_cast<int>(map.rows()), m = static_cast<int>(map.cols());
  const int w = m * zoom, h = n * zoom;
  std::vector<unsigned char> rgb(static_cast<size_t>(3) * std::max(0, w) * std::max(0, h));
  const double top = map.size() > 0 ? map.maxCoeff() : 0.0;
  // The red line marks the best phase: the cyclic diagonal of smallest mean.
  const int phase = n == m && n > 0 ? best_cyclic_phase(map).phase : -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = y / zoom, j = x / zoom;
      auto c = colormap(top > 0 ? map(i, j) / top : 0.0);
      if (phase >= 0 && j == (i + phase) % n) c = {230, 30, 30};
      for (int k = 0; k < 3; ++k) rgb[(static_cast<size_t>(y) * w + x) * 3 + k] = c[k];
    }
  return write_png_rgb(path, w, h, rgb);
}

Result<std::vector<MapFile>> write_motion_maps(const WalkerFeatures& a, const WalkerFeatures& b,
                                               const WeightGroups& groups, const std::string& dir) {
  std::vector<MapFile> files;
  if (a.samples == 0) return InputError{dir, "", "walker has no samples"};
  std::vector<int> all(a.rotations[0].size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  for (Component c : {Component::angles, Component::positions, Component::velocities}) {
    const std::string base = dir + "/" + to_string(c);
    Status s = write_component_map_png(component_map(a, b, c, all), base + ".png");
    if (!s) return s.error();
    files.push_back({c, "", base + ".png"});
    for (int g = 0; g < groups.group_count(); ++g) {
      const std::string p = base + "-" + groups.names[g] + ".png";
      s = write_component_map_png(component_map(a, b, c, groups.joints[g]), p);
      if (!s) return s.error();
      files.push_back({c, groups.names[g], p});
    }
  }
  return files;
}

}  // namespace plm
