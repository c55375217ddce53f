#include "plot/motion_map_figure.h"

#include <algorithm>
#include <cmath>

namespace plm::plot {
namespace {

// The line j = i + o over the rows, in data coordinates (cell centres at integers);
// a cyclic line continues at column o - cols once it leaves the map.
std::vector<Line> diagonal(double o, int rows, int cols, bool cyclic, Stroke s, const std::string& legend) {
  std::vector<Line> out;
  for (double shift : cyclic ? std::vector<double>{0.0, -static_cast<double>(cols)} : std::vector<double>{0.0}) {
    Line l;
    l.stroke = s;
    l.legend = out.empty() ? legend : "";
    const double a = -0.5, b = rows - 0.5;
    l.x = {a + o + shift, b + o + shift};
    l.y = {a, b};
    out.push_back(l);
  }
  return out;
}

}  // namespace

double map_maximum(const std::vector<double>& values) {
  double m = 0;
  for (double v : values)
    if (std::isfinite(v)) m = std::max(m, v);
  return m > 0 ? m : 1.0;
}

Chart motion_map_chart(const MotionMap& m) {
  Chart c;
  c.title = m.title;
  c.x = {.label = m.col_label, .unit = m.axis_unit, .lo = -0.5, .hi = m.cols - 0.5, .integer = true};
  c.y = {.label = m.row_label, .unit = m.axis_unit, .lo = -0.5, .hi = m.rows - 0.5, .integer = true, .reversed = true};
  const double hi = m.hi > m.lo ? m.hi : map_maximum(m.values);
  const double lo = m.hi > m.lo ? m.lo : 0.0;
  c.grid = CellGrid{m.rows, m.cols, m.values, lo, hi};
  c.colour_bar = ColourBar{m.value_label, m.value_unit};
  for (double o : m.diagonals)
    for (Line& l : diagonal(o, m.rows, m.cols, m.cyclic, {kBlue, 1.2, 3}, o == m.diagonals.front() ? m.diagonal_legend : ""))
      c.lines.push_back(l);
  for (double o : m.best)
    for (Line& l : diagonal(o, m.rows, m.cols, m.cyclic, {kRed, 1.4, 0}, o == m.best.front() ? m.best_legend : ""))
      c.lines.push_back(l);
  c.width = 470, c.height = 400;
  return c;
}

}  // namespace plm::plot
