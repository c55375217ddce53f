#pragma once
// A figure for a paper: one chart with titled, ticked axes (units in the axis
// titles), its data layers, a legend or colour bar where colour carries a
// value, written as SVG and PDF (vector) and PNG (2x, for the HTML reports).
//
// The API refuses a figure that would not be publishable: render() fails when
// the title or an axis label is empty, or when a cell grid has no colour bar.
#include <optional>
#include <string>
#include <vector>

#include "plot/canvas.h"
#include "stimuli/result.h"

namespace plm::plot {

// A numeric or categorical axis; `label` is required.
struct Axis {
  std::string label{};                  // what is measured: "response time"
  std::string unit{};                   // "s", "m", "rad"; "" for counts and shares
  std::optional<double> lo{}, hi{};     // fixed ends; otherwise the data's, widened to ticks
  bool include_zero = false;            // extend the data range to 0 (counts, distances)
  bool integer = false;                 // whole-number ticks (counts, frames)
  std::vector<std::string> categories{};  // non-empty: one tick per category at 0, 1, ...
  bool reversed = false;                // first category at the top (matrix rows)
  bool vertical_labels = false;         // category labels read bottom to top
  // "label (unit)", or the label alone without a unit.
  std::string title() const { return unit.empty() ? label : label + " (" + unit + ")"; }
};

enum class Marker { circle, square };

// Points, optionally each with a text label placed where it overlaps nothing.
struct Points {
  std::vector<double> x, y;
  std::vector<std::string> labels;  // empty, or one per point
  Rgb colour = kBlue;
  Marker marker = Marker::circle;
  double radius = 3.5;  // points
  std::string legend;   // "" = not in the legend
};

struct Line {
  std::vector<double> x, y;
  Stroke stroke;
  bool markers = false;  // a dot on every vertex
  std::string legend;
};

// Bars centred at x, `width` data units wide, from 0 to `height`, with
// optional intervals [lo, hi] drawn as error bars.
struct Bars {
  std::vector<double> x, height;
  double width = 0.8;
  std::vector<double> lo, hi;  // empty, or one per bar
  Rgb colour = kBlue;
  std::string legend;
};

// A matrix of values drawn as cells (column c at x = c, row r at y = r) through
// viridis from `lo` (dark) to `hi`; NaN cells are light grey with a cross.
struct CellGrid {
  int rows = 0, cols = 0;
  std::vector<double> values;  // rows·cols, row-major
  double lo = 0, hi = 1;
};

// A reference line: x = at, y = at, or the identity y = x.
struct RefLine {
  enum Kind { vertical, horizontal, identity } kind = vertical;
  double at = 0;
  Stroke stroke{kGrey, 1, 0};
  std::string legend;
};

// The colour scale of a cell grid; `label` required.
struct ColourBar {
  std::string label, unit;
  std::string title() const { return unit.empty() ? label : label + " (" + unit + ")"; }
};

struct Chart {
  std::string title;  // required
  Axis x, y;
  std::vector<Points> points;
  std::vector<Line> lines;
  std::vector<Bars> bars;
  std::optional<CellGrid> grid;
  std::optional<ColourBar> colour_bar;  // required with a grid
  std::vector<RefLine> refs;
  std::vector<std::string> notes;  // short lines in the plot's top-left corner ("r = 0.89")
  bool equal_aspect = false;       // one data unit is as long on both axes (maps)
  double width = 440, height = 320;  // the page, points; with a grid, its cells are square
};

// What makes the chart unpublishable ("" when nothing): a missing title, axis
// label or colour bar label.
std::string missing_labels(const Chart& c);

struct RenderedFigure {
  std::string svg, pdf, png;  // file contents; the PNG at 2 pixels per point
  double width = 0, height = 0;  // points
};

Result<RenderedFigure> render(const Chart& c);

// Renders and writes <stem>.svg, <stem>.pdf and <stem>.png.
Result<RenderedFigure> write_figure(const Chart& c, const std::string& stem);

}  // namespace plm::plot
