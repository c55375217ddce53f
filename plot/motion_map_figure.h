#pragma once
// The motion-map figure both tools draw (plm-stimuli motion-map, plm-fit
// maps): the distance of every frame (or sample) of one clip to every frame of
// another as cells, ticked frame axes, a colour bar in the distance's unit, and
// diagonals for the detected period or the best blending line / phase.
#include <string>
#include <vector>

#include "plot/figure.h"

namespace plm::plot {

// How the colour scale is chosen: `own` spans 0 to this map's maximum,
// `shared` spans a range given by the caller (the same for maps to compare).
enum class MapScale { own, shared };

struct MotionMap {
  std::string title;
  int rows = 0, cols = 0;
  std::vector<double> values;       // rows·cols, row-major: row i = frame i of the first clip
  std::string row_label, col_label;  // "frame of M1"
  std::string axis_unit = "frames";  // "frames" or "samples"
  std::string value_label, value_unit;  // "mean joint distance", "m"
  double lo = 0, hi = 0;                // colour range (hi <= lo: 0 to the maximum)
  std::vector<double> diagonals;         // offsets o of lines j = i + o (frames), e.g. ±period
  std::string diagonal_legend;           // "detected period"
  std::vector<double> best;              // offsets of the best blending line / phase
  std::string best_legend;               // "best blending line"
  bool cyclic = false;                   // the best line wraps around (cyclic samples)
};

// The chart of a motion map, ready for write_figure().
Chart motion_map_chart(const MotionMap& m);

// The colour range of `own` (0 to the largest value) for one map's values.
double map_maximum(const std::vector<double>& values);

}  // namespace plm::plot
