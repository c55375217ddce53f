#pragma once
// k-means (k-means++ seeding, restarts, lowest inertia) with fuzzy c-means style
// soft memberships, the dividing line on an axis, and agreement with labels.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace plm::analysis {

struct KMeansResult {
  int k = 2;
  std::uint64_t seed = 0;
  int restarts = 0;
  std::vector<int> labels;      // #P: cluster index per point
  Eigen::MatrixXd centroids;    // k by #D
  double inertia = 0;           // sum of squared distances to the own centroid
  Eigen::MatrixXd membership;   // #P by k: fuzzy memberships (m = 2), rows sum to 1
};

// Lloyd's k-means on the rows of X, `restarts` runs from k-means++ seeds drawn
// from one generator seeded with `seed`; the run with the lowest inertia wins.
// Memberships from the final centroids: u_ik = 1 / sum_j (d_ik / d_ij)^2.
//   X  #P by #D points (no NaN)
KMeansResult kmeans(const Eigen::MatrixXd& X, int k, std::uint64_t seed, int restarts = 20);

// Renumbers clusters so that their mean `axis` value increases with the index
// (cluster 0 lies at the low end of, e.g., the first principal component).
//   axis  #P values
void order_clusters_by_axis(KMeansResult& r, const Eigen::VectorXd& axis);

// Where the membership of cluster 0 crosses 50 % walking along `axis` (linear
// interpolation between neighbours in axis order): the paper's dividing line.
struct MembershipCrossing {
  bool found = false;
  double position = 0;    // on the axis
  int after_rank = -1;    // the line falls between ranks after_rank and after_rank+1 of `order`
  int crossings = 0;      // how many times membership crosses 50 % along the axis
};
//   order  point indices sorted by axis value
MembershipCrossing membership_crossing(const KMeansResult& r, const Eigen::VectorXd& axis,
                                       const std::vector<int>& order);

// Agreement of a 2-cluster partition with labels (e.g. gender), best of the two
// cluster-to-label assignments over the two most frequent non-empty labels.
struct LabelAgreement {
  bool available = false;           // false when fewer than two distinct labels
  std::vector<std::string> cluster_label;  // k: the label each cluster stands for
  int labelled = 0, agreeing = 0;
  double fraction = 0;              // agreeing / labelled
  std::vector<int> misplaced;       // labelled points whose cluster stands for another label
};
//   labels  #P strings, "" = unknown
LabelAgreement label_agreement(const std::vector<int>& clusters, const std::vector<std::string>& labels);

}  // namespace plm::analysis
