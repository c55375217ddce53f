#include "analysis/kmeans.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "stimuli/random.h"

namespace plm::analysis {
namespace {

double sq_dist(const Eigen::MatrixXd& X, int i, const Eigen::MatrixXd& C, int c) {
  return (X.row(i) - C.row(c)).squaredNorm();
}

// k-means++: each next centre is drawn with probability proportional to the
// squared distance to the nearest centre chosen so far (spreads the seeds out).
Eigen::MatrixXd seed_plus_plus(const Eigen::MatrixXd& X, int k, Random& rng) {
  const int n = static_cast<int>(X.rows());
  Eigen::MatrixXd C(k, X.cols());
  C.row(0) = X.row(rng.below(n));
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  for (int c = 1; c < k; ++c) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], sq_dist(X, i, C, c - 1));
      total += d2[i];
    }
    int pick = 0;
    if (total > 0) {
      double u = rng.uniform(0.0, total);
      for (pick = 0; pick < n - 1; ++pick) {
        if (u < d2[pick]) break;
        u -= d2[pick];
      }
    } else {
      pick = rng.below(n);
    }
    C.row(c) = X.row(pick);
  }
  return C;
}

struct Run {
  std::vector<int> labels;
  Eigen::MatrixXd C;
  double inertia = 0;
};

Run lloyd(const Eigen::MatrixXd& X, Eigen::MatrixXd C) {
  const int n = static_cast<int>(X.rows()), k = static_cast<int>(C.rows());
  Run r;
  r.labels.assign(n, -1);
  for (int iter = 0; iter < 300; ++iter) {
    // Assignment step: nearest centroid.
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double d = sq_dist(X, i, C, c);
        if (d < bd) bd = d, best = c;
      }
      if (best != r.labels[i]) r.labels[i] = best, changed = true;
    }
    if (!changed && iter > 0) break;
    // Update step: centroid = mean of its members; an emptied cluster takes the
    // point farthest from its centroid so k clusters survive.
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, X.cols());
    std::vector<int> count(k, 0);
    for (int i = 0; i < n; ++i) sum.row(r.labels[i]) += X.row(i), ++count[r.labels[i]];
    for (int c = 0; c < k; ++c) {
      if (count[c] > 0) {
        C.row(c) = sum.row(c) / count[c];
      } else {
        int far = 0;
        double fd = -1;
        for (int i = 0; i < n; ++i) {
          const double d = sq_dist(X, i, C, r.labels[i]);
          if (d > fd) fd = d, far = i;
        }
        C.row(c) = X.row(far);
      }
    }
  }
  r.C = C;
  r.inertia = 0;
  for (int i = 0; i < n; ++i) r.inertia += sq_dist(X, i, C, r.labels[i]);
  return r;
}

}  // namespace

KMeansResult kmeans(const Eigen::MatrixXd& X, int k, std::uint64_t seed, int restarts) {
  KMeansResult out;
  out.k = k;
  out.seed = seed;
  out.restarts = std::max(1, restarts);
  const int n = static_cast<int>(X.rows());
  if (n == 0 || k <= 0) return out;
  k = std::min(k, n);
  out.k = k;
  Random rng(seed);
  Run best;
  best.inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < out.restarts; ++r) {
    Run run = lloyd(X, seed_plus_plus(X, k, rng));
    if (run.inertia < best.inertia - 1e-12) best = std::move(run);
  }
  out.labels = best.labels;
  out.centroids = best.C;
  out.inertia = best.inertia;
  // Fuzzy c-means membership with m = 2: u_ik = 1 / sum_j (d_ik/d_ij)^(2/(m-1)).
  out.membership.resize(n, k);
  for (int i = 0; i < n; ++i) {
    std::vector<double> d(k);
    int zero = -1;
    for (int c = 0; c < k; ++c) {
      d[c] = std::sqrt(sq_dist(X, i, best.C, c));
      if (d[c] == 0) zero = c;
    }
    for (int c = 0; c < k; ++c) {
      if (zero >= 0) {
        out.membership(i, c) = c == zero ? 1.0 : 0.0;
        continue;
      }
      double s = 0;
      for (int j = 0; j < k; ++j) s += (d[c] / d[j]) * (d[c] / d[j]);
      out.membership(i, c) = 1.0 / s;
    }
  }
  return out;
}

void order_clusters_by_axis(KMeansResult& r, const Eigen::VectorXd& axis) {
  const int k = r.k;
  std::vector<double> mean(k, 0);
  std::vector<int> count(k, 0);
  for (size_t i = 0; i < r.labels.size(); ++i) mean[r.labels[i]] += axis(i), ++count[r.labels[i]];
  std::vector<int> perm(k);
  for (int c = 0; c < k; ++c) perm[c] = c, mean[c] = count[c] ? mean[c] / count[c] : 0;
  std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return mean[a] < mean[b]; });
  std::vector<int> new_of_old(k);
  for (int c = 0; c < k; ++c) new_of_old[perm[c]] = c;
  for (int& l : r.labels) l = new_of_old[l];
  Eigen::MatrixXd C = r.centroids, M = r.membership;
  for (int c = 0; c < k; ++c) {
    C.row(new_of_old[c]) = r.centroids.row(c);
    M.col(new_of_old[c]) = r.membership.col(c);
  }
  r.centroids = C;
  r.membership = M;
}

MembershipCrossing membership_crossing(const KMeansResult& r, const Eigen::VectorXd& axis,
                                       const std::vector<int>& order) {
  MembershipCrossing best;
  if (r.membership.cols() < 2) return best;
  const int n = static_cast<int>(order.size());
  int best_score = -1;
  for (int q = 0; q + 1 < n; ++q) {
    const int i = order[q], j = order[q + 1];
    const double ui = r.membership(i, 0) - 0.5, uj = r.membership(j, 0) - 0.5;
    if ((ui >= 0) == (uj >= 0)) continue;
    ++best.crossings;
    // Choose among several crossings the one that best separates the hard
    // clusters: cluster 0 to its left, cluster 1 to its right.
    int score = 0;
    for (int p = 0; p < n; ++p) score += (r.labels[order[p]] == (p <= q ? 0 : 1));
    if (score > best_score) {
      best_score = score;
      best.found = true;
      best.after_rank = q;
      // Linear interpolation of the membership between the two neighbours.
      const double t = ui / (ui - uj);
      best.position = axis(i) + t * (axis(j) - axis(i));
    }
  }
  return best;
}

LabelAgreement label_agreement(const std::vector<int>& clusters, const std::vector<std::string>& labels) {
  LabelAgreement a;
  std::map<std::string, int> freq;
  for (const auto& l : labels)
    if (!l.empty()) ++freq[l];
  if (freq.size() < 2 || clusters.size() != labels.size()) return a;
  std::vector<std::pair<std::string, int>> by_freq(freq.begin(), freq.end());
  std::stable_sort(by_freq.begin(), by_freq.end(), [](auto& x, auto& y) { return x.second > y.second; });
  const std::string L0 = by_freq[0].first, L1 = by_freq[1].first;
  a.available = true;
  // Try both cluster-to-label assignments; keep the one that agrees more.
  int best = -1;
  for (int swap = 0; swap < 2; ++swap) {
    const std::vector<std::string> cl = swap ? std::vector<std::string>{L1, L0} : std::vector<std::string>{L0, L1};
    int agree = 0, labelled = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      if (labels[i].empty()) continue;
      ++labelled;
      agree += clusters[i] >= 0 && clusters[i] < 2 && cl[clusters[i]] == labels[i];
    }
    if (agree > best) {
      best = agree;
      a.cluster_label = cl;
      a.labelled = labelled;
      a.agreeing = agree;
    }
  }
  a.fraction = a.labelled ? static_cast<double>(a.agreeing) / a.labelled : 0.0;
  for (size_t i = 0; i < labels.size(); ++i)
    if (!labels[i].empty() && !(clusters[i] >= 0 && clusters[i] < 2 && a.cluster_label[clusters[i]] == labels[i]))
      a.misplaced.push_back(static_cast<int>(i));
  return a;
}

}  // namespace plm::analysis
