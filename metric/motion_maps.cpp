#include "metric/motion_maps.h"

#include <algorithm>

#include "metric/clip_alignment.h"
#include "metric/fit_figures.h"
#include "metric/frame_metric.h"
#include "plot/motion_map_figure.h"
#include "stimuli/parallel.h"

namespace plm {
namespace {

std::vector<int> all_joints(const WalkerFeatures& a) {
  std::vector<int> all(a.rotations.empty() ? 0 : a.rotations[0].size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  return all;
}

const Component kComponents[] = {Component::angles, Component::positions, Component::velocities};

plot::MotionMap as_figure(const Eigen::MatrixXd& map, Component c, const std::string& group, const std::string& a_name,
                          const std::string& b_name, double top) {
  plot::MotionMap m;
  m.title = "Motion map " + a_name + " vs " + b_name + ": " + to_string(c) + (group.empty() ? "" : ", " + group);
  m.rows = static_cast<int>(map.rows()), m.cols = static_cast<int>(map.cols());
  for (Eigen::Index i = 0; i < map.rows(); ++i)
    for (Eigen::Index j = 0; j < map.cols(); ++j) m.values.push_back(map(i, j));
  m.row_label = "phase sample of " + a_name;
  m.col_label = "phase sample of " + b_name;
  m.axis_unit = "samples";
  m.value_label = std::string("summed ") + (c == Component::angles ? "angle" : c == Component::positions ? "position" : "velocity") + " difference";
  m.value_unit = component_unit(c);
  if (top > 0) m.lo = 0, m.hi = top;
  // The red line marks the best phase: the cyclic diagonal of smallest mean.
  if (map.rows() == map.cols() && map.rows() > 0) {
    m.best = {static_cast<double>(best_cyclic_phase(map).phase)};
    m.best_legend = "best phase (" + std::to_string(best_cyclic_phase(map).phase) + " samples)";
    m.cyclic = true;
  }
  return m;
}

}  // namespace

Eigen::MatrixXd component_map(const WalkerFeatures& a, const WalkerFeatures& b, Component component,
                              const std::vector<int>& joints) {
  const int n = a.samples, m = b.samples;
  if (n == 0 || m == 0) return Eigen::MatrixXd::Zero(n, m);
  Eigen::MatrixXd M(n, m);  // every entry is written below
  // One Manhattan term weighting each listed joint once (twice if listed
  // twice), through the runtime's float kernels on every core.
  const int J = static_cast<int>(a.rotations[0].size());
  std::vector<double> w(J, 0.0);
  for (int k : joints)
    if (k >= 0 && k < J) w[k] += 1.0;
  auto metric = FrameMetric::create(J, {{component, Shaping::manhattan, 1.0, 1.0, std::move(w)}});
  if (!metric) return Eigen::MatrixXd::Zero(n, m);
  const int threads = default_threads();
  const FrameFeatures fa = pack_features(a), fb = pack_features(b);
  // A block of rows of M at a time, so the float map never exists whole
  // beside it; computed as the block's transpose (b against those frames of
  // a: the distance is symmetric), which is M's column-major order.
  constexpr int kRows = 256;
  std::vector<float> block(static_cast<size_t>(std::min(n, kRows)) * m);
  for (int i0 = 0; i0 < n; i0 += kRows) {
    const int rows = std::min(kRows, n - i0);
    std::vector<int> idx(rows);
    for (int r = 0; r < rows; ++r) idx[r] = i0 + r;
    const std::span<float> out(block.data(), static_cast<size_t>(rows) * m);
    if (!metric->motion_map(fb, fa.subset(idx), out, threads)) return Eigen::MatrixXd::Zero(n, m);
    for (int j = 0; j < m; ++j)
      for (int r = 0; r < rows; ++r) M(i0 + r, j) = out[static_cast<size_t>(j) * rows + r];
  }
  return M;
}

MapScales map_maxima(const WalkerFeatures& a, const WalkerFeatures& b, const WeightGroups& groups, bool shared) {
  MapScales s;
  if (a.samples == 0 || b.samples == 0) return s;
  for (Component c : kComponents) {
    const std::string base = to_string(c);
    s[base] = component_map(a, b, c, all_joints(a)).maxCoeff();
    double groups_top = 0;
    for (int g = 0; g < groups.group_count(); ++g) {
      const double top = component_map(a, b, c, groups.joints[g]).maxCoeff();
      s[base + "-" + groups.names[g]] = top;
      groups_top = std::max(groups_top, top);
    }
    if (shared)
      for (int g = 0; g < groups.group_count(); ++g) s[base + "-" + groups.names[g]] = groups_top;
  }
  return s;
}

Result<std::vector<MapFile>> write_motion_maps(const WalkerFeatures& a, const WalkerFeatures& b,
                                               const WeightGroups& groups, const std::string& dir,
                                               const std::string& a_name, const std::string& b_name,
                                               const MapScales& scales) {
  std::vector<MapFile> files;
  if (a.samples == 0) return InputError{dir, "", "walker has no samples"};
  auto top = [&](const std::string& key) { return scales.count(key) ? scales.at(key) : 0.0; };
  auto write = [&](Component c, const std::string& group, const std::vector<int>& joints) -> Status {
    const std::string key = std::string(to_string(c)) + (group.empty() ? "" : "-" + group);
    auto f = plot::write_figure(plot::motion_map_chart(as_figure(component_map(a, b, c, joints), c, group, a_name, b_name, top(key))),
                                dir + "/" + key);
    if (!f) return f.error();
    files.push_back({c, group, dir + "/" + key + ".png", f->png});
    return Ok{};
  };
  for (Component c : kComponents) {
    if (Status s = write(c, "", all_joints(a)); !s) return s.error();
    for (int g = 0; g < groups.group_count(); ++g)
      if (Status s = write(c, groups.names[g], groups.joints[g]); !s) return s.error();
  }
  return files;
}

}  // namespace plm
