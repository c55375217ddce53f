#pragma once
// The median of a sample as the retargeting and the walk check use it: the
// element at index n/2 of the sorted sample (the upper middle one for an
// even count, no averaging); 0 for an empty sample.
#include <algorithm>
#include <vector>

namespace plm {

inline double upper_median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace plm
