#pragma once
// Everything plm-analyze computes from the selected trials, in one struct.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/choice.h"
#include "analysis/difference_matrix.h"
#include "analysis/kmeans.h"
#include "analysis/mds.h"
#include "analysis/pca.h"
#include "analysis/reliability.h"
#include "analysis/triangle_inequality.h"
#include "analysis/triangle_null.h"

namespace plm::analysis {

struct AnalysisOptions {
  std::uint64_t seed = 1;     // k-means, split-half, bootstrap and the triangle null draw from this
  int kmeans_restarts = 20;
  int split_half_repeats = 1000;
  int bootstrap_repeats = 1000;
  int triangle_null_permutations = 200;
};

struct StudyAnalysis {
  std::uint64_t seed = 0;
  PairCounts counts;
  Eigen::MatrixXd difference;  // #W by #W, NaN = missing
  Coverage coverage;
  TriangleReport triangle;
  TriangleNull triangle_null;  // the same trials answered at random
  PcaResult pca;
  KMeansResult kmeans;         // clusters numbered along the first component (0 = low end)
  MembershipCrossing crossing; // the dividing line on the first component
  LabelAgreement agreement;    // available when walkers carry labels
  SplitHalf split_half;
  BootstrapCi bootstrap;
  MdsResult mds;
  std::vector<ParticipantAgreement> participants;  // per included participant
};

//   n_walkers     size of the matrix
//   participants  number of participants (Choice::participant in [0, participants))
//   labels        #W walker labels, "" = unknown
StudyAnalysis analyse(int n_walkers, int participants, const std::vector<Choice>& choices,
                      const std::vector<std::string>& labels, const AnalysisOptions& options);

}  // namespace plm::analysis
