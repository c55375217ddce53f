#pragma once
// Triangle inequality check of a (possibly incomplete) difference matrix.
#include <vector>

#include <Eigen/Core>

namespace plm::analysis {

// One failing inequality: D(a,b) > D(a,c) + D(c,b).
struct TriangleFailure {
  int a = 0, b = 0;  // the long side
  int c = 0;         // the detour walker
  double violation = 0;  // D(a,b) - D(a,c) - D(c,b) > 0
};

struct TriangleReport {
  long long satisfied = 0;
  long long total = 0;     // 3 per unordered triple with all three entries present
  double fraction = 0;     // satisfied / total (NaN when total = 0)
  std::vector<TriangleFailure> failures;  // worst (largest violation) first
};

// Over every unordered triple {i,j,k} whose three entries are present, each of
// its three inequalities counts once. `tolerance` absorbs rounding (equality holds).
//   D  #W by #W, NaN = missing
TriangleReport check_triangle_inequality(const Eigen::MatrixXd& D, double tolerance = 1e-12);

// The same fraction without the failure list: the cheap form for resampling.
//   D  #W by #W, NaN = missing; returns NaN when no triple is complete
double triangle_fraction(const Eigen::MatrixXd& D, double tolerance = 1e-12);

}  // namespace plm::analysis
