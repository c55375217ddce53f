#pragma once
// How much to trust the matrix: split-half reliability over participants (the
// noise ceiling for a fitted metric), bootstrap intervals per cell, and how well
// each participant agrees with the others.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "analysis/choice.h"
#include "analysis/difference_matrix.h"

namespace plm::analysis {

// Pair counts per participant: entry p holds only participant p's trials.
//   participants  number of participants (indices in `trials` are in [0, participants))
std::vector<PairCounts> counts_per_participant(int n_walkers, int participants, const std::vector<Choice>& trials);

struct SplitHalf {
  bool available = false;  // needs >= 2 participants with trials
  int repeats = 0;         // repeats that produced a correlation
  double r = 0;            // mean Pearson r between the halves' matrices
  double r_p025 = 0, r_p975 = 0;  // spread of r over the random splits
  double spearman_brown = 0;      // 2r / (1 + r): reliability of the full-size matrix
};

// Random halves of the participants (floor(P/2) vs the rest), `repeats` times
// from `seed`; each split correlates the halves' D over pairs present in both.
SplitHalf split_half_reliability(const std::vector<PairCounts>& per_participant, int repeats, std::uint64_t seed);

struct BootstrapCi {
  int repeats = 0;
  Eigen::MatrixXd lo, hi;  // #W by #W: 2.5 and 97.5 percentiles of D per cell (NaN when never present)
};

// Resamples participants with replacement, `repeats` times from `seed`.
BootstrapCi bootstrap_ci(const std::vector<PairCounts>& per_participant, int repeats, std::uint64_t seed);

// One participant's fit with everyone else.
struct ParticipantAgreement {
  double top_pair = 0;     // share of their trials where they chose the rest's most similar pair (chance 1/6)
  int trials_scored = 0;   // trials where the rest had data for the chosen pair
  double correlation = 0;  // Pearson r of their own D with the leave-one-out D (NaN if undefined)
};

// Leave-one-out agreement for each participant.
std::vector<ParticipantAgreement> participant_agreement(int n_walkers, int participants,
                                                        const std::vector<Choice>& trials);

// Linear-interpolated percentile (q in [0, 1]) of unsorted values; NaN when empty.
double percentile(std::vector<double> v, double q);

}  // namespace plm::analysis
