#pragma once
// Motion maps per component and per weight group (the paper's Figure 6):
// M(i, j) = Σ_{k∈g} x_k(a_i, b_j) for every sample pair of two loops, drawn
// with sample axes, a colour bar in the component's unit and the best phase.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "metric/metric.h"

namespace plm {

// N by N map of the summed per-joint differences of `joints` (radians, m or
// m/s), computed in float by FrameMetric's kernels on every core (relative
// error below 1e-6; metric/frame_metric.h).
Eigen::MatrixXd component_map(const WalkerFeatures& a, const WalkerFeatures& b, Component component,
                              const std::vector<int>& joints);

struct MapFile {
  Component component;
  std::string group;  // "" for the whole component (all joints)
  std::string path;   // the PNG; the SVG and PDF sit beside it
  std::string png;    // the PNG's bytes
};

// The top of the colour scale of each map kind: key "<component>" for the
// whole component, "<component>-<group>" for a group. Maps of one kind share a
// colour scale only when they are given the same top.
using MapScales = std::map<std::string, double>;

// The largest value of every map kind of a and b (for MapScale::shared);
// `shared` also gives every group of a component one top (the largest group's).
MapScales map_maxima(const WalkerFeatures& a, const WalkerFeatures& b, const WeightGroups& groups, bool shared);

// Writes <dir>/<component>.{svg,pdf,png} and <dir>/<component>-<group>.* for
// all three components and every group, named `a_name` and `b_name` in the
// axes. `scales` (from map_maxima; may be empty) fixes the colour tops; maps
// without an entry span 0 to their own maximum. The directory must exist.
Result<std::vector<MapFile>> write_motion_maps(const WalkerFeatures& a, const WalkerFeatures& b,
                                               const WeightGroups& groups, const std::string& dir,
                                               const std::string& a_name = "A", const std::string& b_name = "B",
                                               const MapScales& scales = {});

}  // namespace plm
