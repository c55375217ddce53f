#pragma once
// The report's figures, drawn into RGB images.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/raster.h"

namespace plm::analysis {

// The difference matrix as a heat map in `order` (the paper's Figure 4): dark =
// similar (D near 0), light = different; missing cells grey with a cross; a
// dashed green line between ranks `after_rank` and `after_rank`+1 (none if < 0).
//   D  #W by #W, NaN = missing; ids #W; order: walker indices
Image heatmap_figure(const Eigen::MatrixXd& D, const std::vector<std::string>& ids,
                     const std::vector<int>& order, int after_rank);

// Cluster memberships of each walker along `order` (the paper's Figure 3), one
// curve per cluster named `names`, and the dividing line after `after_rank`.
//   membership  #W by 2
Image membership_figure(const Eigen::MatrixXd& membership, const std::vector<std::string>& ids,
                        const std::vector<int>& order, int after_rank, const std::vector<std::string>& names);

// The 2-D classical MDS map: one disc per walker coloured by cluster, its id beside it.
//   coords  #W by 2
Image mds_figure(const Eigen::MatrixXd& coords, const std::vector<std::string>& ids,
                 const std::vector<int>& clusters, const std::vector<std::string>& labels);

// Histogram of response times (seconds), about 40 bins from 0 to the largest.
Image rt_histogram_figure(const std::vector<double>& rts_s);

}  // namespace plm::analysis
