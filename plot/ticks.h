#pragma once
// Tick marks of a numeric axis at "nice" values (1, 2, 2.5 or 5 times a power
// of ten), with labels that show just the digits the step needs.
#include <string>
#include <vector>

namespace plm::plot {

struct Tick {
  double value;
  std::string label;
};

// About `target` ticks covering [lo, hi] (only ticks inside the range);
// `integer` keeps steps of at least 1 (for counts and frame numbers).
std::vector<Tick> nice_ticks(double lo, double hi, int target = 5, bool integer = false);

// [lo, hi] widened outwards to the nearest tick step (so the axis ends on a
// tick); a zero-width range becomes one unit wide.
std::pair<double, double> nice_range(double lo, double hi, int target = 5, bool integer = false);

}  // namespace plm::plot
