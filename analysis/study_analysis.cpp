#include "analysis/study_analysis.h"

#include "analysis/impute.h"

namespace plm::analysis {

StudyAnalysis analyse(int n, int participants, const std::vector<Choice>& choices,
                      const std::vector<std::string>& labels, const AnalysisOptions& o) {
  StudyAnalysis a;
  a.seed = o.seed;
  a.counts = count_pairs(n, choices);
  a.difference = difference_from_counts(a.counts);
  a.coverage = pair_coverage(a.counts);
  a.triangle = check_triangle_inequality(a.difference);
  a.pca = pca_rows(a.difference);
  // k-means on the same rows as PCA (missing imputed the same way).
  a.kmeans = kmeans(impute_column_mean(a.difference), 2, o.seed, o.kmeans_restarts);
  if (a.pca.scores.cols() > 0) {
    const Eigen::VectorXd pc1 = a.pca.scores.col(0);
    order_clusters_by_axis(a.kmeans, pc1);
    a.crossing = membership_crossing(a.kmeans, pc1, a.pca.order);
  }
  a.agreement = label_agreement(a.kmeans.labels, labels);
  const std::vector<PairCounts> pp = counts_per_participant(n, participants, choices);
  // Independent streams for the resampling methods, all derived from the one seed.
  a.split_half = split_half_reliability(pp, o.split_half_repeats, o.seed + 1);
  a.bootstrap = bootstrap_ci(pp, o.bootstrap_repeats, o.seed + 2);
  a.triangle_null = triangle_null(n, choices, a.triangle.fraction, o.triangle_null_permutations, o.seed + 3);
  a.mds = classical_mds(a.difference);
  a.participants = participant_agreement(n, participants, choices);
  return a;
}

}  // namespace plm::analysis
