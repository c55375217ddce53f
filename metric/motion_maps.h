#pragma once
// Motion maps per component and per weight group (the paper's Figure 6):
// M(i, j) = Σ_{k∈g} x_k(a_i, b_j) for every sample pair of two loops.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "metric/metric.h"

namespace plm {

// N by N map of the summed per-joint differences of `joints` (radians, m or m/s).
Eigen::MatrixXd component_map(const WalkerFeatures& a, const WalkerFeatures& b, Component component,
                              const std::vector<int>& joints);

// Writes the map as PNG (dark = similar, scaled to its own maximum), `zoom`
// pixels per sample, with the best phase's cyclic diagonal drawn in red.
Status write_component_map_png(const Eigen::MatrixXd& map, const std::string& path, int zoom = 2);

struct MapFile {
  Component component;
  std::string group;  // "" for the whole component (all joints)
  std::string path;
};

// Writes <dir>/<component>.png and <dir>/<component>-<group>.png for all three
// components and every group. The directory must exist.
Result<std::vector<MapFile>> write_motion_maps(const WalkerFeatures& a, const WalkerFeatures& b,
                                               const WeightGroups& groups, const std::string& dir);

}  // namespace plm
