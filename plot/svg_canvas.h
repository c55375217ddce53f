#pragma once
// The SVG backend of Canvas: text stays text (<text> in DejaVu Sans, so a
// journal's editor can change it and a test can read it), shapes are vector,
// cell rasters are embedded PNG images drawn without smoothing.
#include <string>

#include "plot/canvas.h"

namespace plm::plot {

class SvgCanvas final : public Canvas {
 public:
  // A page of width by height points, titled `title` (<title>, for screen readers).
  SvgCanvas(double width, double height, const std::string& title);
  void rect(double x, double y, double w, double h, Rgb fill) override;
  void rect_outline(double x, double y, double w, double h, const Stroke& s) override;
  void polyline(const std::vector<Point>& pts, const Stroke& s) override;
  void circle(double cx, double cy, double r, Rgb fill, Rgb edge) override;
  void text(double x, double y, const std::string& s, const Font& f, Anchor anchor, double degrees,
            Rgb colour) override;
  void cells(double x, double y, double w, double h, int cols, int rows, const std::vector<Rgb>& rgb) override;
  void clip(double x, double y, double w, double h) override;
  void unclip() override;
  // The finished document.
  std::string finish();

 private:
  std::string body_;
  int clips_ = 0, open_clips_ = 0;
};

}  // namespace plm::plot
