#pragma once
// The report's figures as charts of the plotting module (plot/figure.h), which
// writes each as SVG, PDF and PNG with titled axes and a legend or colour bar.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "plot/figure.h"

namespace plm::analysis {

// The difference matrix as a heat map in `order` (the paper's Figure 4): dark =
// similar (D near 0), a 0-1 colour bar; missing cells grey with a cross; the
// cluster threshold as a dashed green line after rank `after_rank` (none if < 0).
//   D  #W by #W, NaN = missing; ids #W; order: walker indices
plot::Chart heatmap_figure(const Eigen::MatrixXd& D, const std::vector<std::string>& ids,
                           const std::vector<int>& order, int after_rank);

// Fuzzy cluster memberships of each walker along `order` (the paper's Figure 3),
// one line per cluster named `names`, and the dividing line after `after_rank`.
//   membership  #W by 2, shares in [0, 1]
plot::Chart membership_figure(const Eigen::MatrixXd& membership, const std::vector<std::string>& ids,
                              const std::vector<int>& order, int after_rank, const std::vector<std::string>& names);

// The 2-D classical MDS map, equal aspect: one marker per walker, coloured by
// its label, shaped by its k-means cluster, its id beside it where it overlaps nothing.
//   coords  #W by 2, in units of D
plot::Chart mds_figure(const Eigen::MatrixXd& coords, const std::vector<std::string>& ids,
                       const std::vector<int>& clusters, const std::vector<std::string>& labels);

// Histogram of response times: seconds (x) against trials (y), about 40 bins.
plot::Chart rt_histogram_figure(const std::vector<double>& rts_s);

// Pair coverage: how many pairs (y) were shown how many times (x); a note
// counts the pairs never shown.
//   shown  #W by #W counts, symmetric; only a < b is read
plot::Chart coverage_figure(const Eigen::MatrixXi& shown);

}  // namespace plm::analysis
