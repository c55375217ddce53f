#pragma once
// What a figure is drawn on: a page in points (1/72 inch), origin top left,
// y down. Two backends draw the same calls: CairoCanvas (PDF, PNG) and
// SvgCanvas (SVG with real <text> elements). Text is measured by cairo for both.
#include <string>
#include <vector>

#include "plot/colour.h"

namespace plm::plot {

struct Point {
  double x = 0, y = 0;
};

enum class Anchor { start, middle, end };  // horizontal alignment of text at its point

struct Font {
  double size = 10;  // points
  bool bold = false;
};

// Stroke of a line: width in points, dash length in points (0 = solid).
struct Stroke {
  Rgb colour = kBlack;
  double width = 1;
  double dash = 0;
};

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void rect(double x, double y, double w, double h, Rgb fill) = 0;
  virtual void rect_outline(double x, double y, double w, double h, const Stroke& s) = 0;
  virtual void polyline(const std::vector<Point>& pts, const Stroke& s) = 0;
  virtual void circle(double cx, double cy, double r, Rgb fill, Rgb edge) = 0;
  // Text whose baseline passes through (x, y), aligned by `anchor`, rotated by
  // `degrees` counter-clockwise about (x, y) (90 reads bottom to top).
  virtual void text(double x, double y, const std::string& s, const Font& f, Anchor anchor, double degrees,
                    Rgb colour) = 0;
  // A raster of cols by rows cells (row-major, top row first) stretched over
  // the box without smoothing, so each cell stays a sharp square.
  virtual void cells(double x, double y, double w, double h, int cols, int rows, const std::vector<Rgb>& rgb) = 0;
  // Restricts drawing to a box until unclip().
  virtual void clip(double x, double y, double w, double h) = 0;
  virtual void unclip() = 0;
};

// Width of `s` in points when set in DejaVu Sans (cairo's metrics).
double text_width(const std::string& s, const Font& f);
// Height above the baseline of capital letters, in points (for centring text).
inline double cap_height(const Font& f) { return 0.73 * f.size; }

}  // namespace plm::plot
