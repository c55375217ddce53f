#pragma once
// Clip alignment: both loops are resampled to N samples per cycle (a uniform
// time warp of one cycle onto the other); the remaining freedom is the cyclic
// phase offset φ, searched over all N offsets.
#include <Eigen/Core>

namespace plm {

struct PhaseAlignment {
  int phase = 0;        // φ in [0, N): sample i of a is matched to sample (i+φ) mod N of b
  double mean = 0.0;    // mean over i of D(i, (i+φ) mod N) at that φ
};

// Mean along every cyclic diagonal of a frame-distance matrix.
//   D  N by N, D(i,j) = distance of sample i of a and sample j of b
//   returns  N means, entry φ = (1/N) Σ_i D(i, (i+φ) mod N)
Eigen::VectorXd cyclic_diagonal_means(const Eigen::MatrixXd& D);

// The phase with the smallest mean (the first on ties).
PhaseAlignment best_cyclic_phase(const Eigen::MatrixXd& D);

}  // namespace plm
