#pragma once
// Places point labels so that none overlaps another label, a point or the
// edge of the plot: each label tries eight spots around its point and takes
// the first free one (the least covered one when none is free).
#include <string>
#include <vector>

#include "plot/canvas.h"

namespace plm::plot {

struct Box {
  double x0, y0, x1, y1;  // page points, y down
};

struct PlacedLabel {
  double x, y;  // baseline start of the text
  Box box;
};

// Labels of `texts` at `font` beside the points `at` (page points) of marker
// radius `radius`, kept inside `area`.
std::vector<PlacedLabel> place_labels(const std::vector<Point>& at, const std::vector<std::string>& texts,
                                      const Font& font, double radius, const Box& area);

// Area of the overlap of two boxes (0 when apart).
double overlap(const Box& a, const Box& b);

}  // namespace plm::plot
