#include "plot/svg_canvas.h"

#include "plot/cairo_canvas.h"
#include "plot/html.h"
#include "stimuli/base64.h"

namespace plm::plot {
namespace {

std::string n(double v) { return fmt(v, "%.2f"); }

std::string stroke_attrs(const Stroke& s) {
  std::string a = " fill=\"none\" stroke=\"" + hex(s.colour) + "\" stroke-width=\"" + n(s.width) + "\"";
  if (s.dash > 0) a += " stroke-dasharray=\"" + n(s.dash) + "\"";
  return a;
}

}  // namespace

SvgCanvas::SvgCanvas(double width, double height, const std::string& title) {
  body_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
          n(width) + "pt\" height=\"" + n(height) + "pt\" viewBox=\"0 0 " + n(width) + " " + n(height) +
          "\" font-family=\"DejaVu Sans, sans-serif\">\n<title>" + html_escape(title) + "</title>\n<rect width=\"" +
          n(width) + "\" height=\"" + n(height) + "\" fill=\"#ffffff\"/>\n";
}

void SvgCanvas::rect(double x, double y, double w, double h, Rgb fill) {
  body_ += "<rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(w) + "\" height=\"" + n(h) + "\" fill=\"" +
           hex(fill) + "\"/>\n";
}

void SvgCanvas::rect_outline(double x, double y, double w, double h, const Stroke& s) {
  body_ += "<rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(w) + "\" height=\"" + n(h) + "\"" +
           stroke_attrs(s) + "/>\n";
}

void SvgCanvas::polyline(const std::vector<Point>& pts, const Stroke& s) {
  if (pts.size() < 2) return;
  body_ += "<polyline points=\"";
  for (const Point& p : pts) body_ += n(p.x) + "," + n(p.y) + " ";
  body_ += "\"" + stroke_attrs(s) + "/>\n";
}

void SvgCanvas::circle(double cx, double cy, double r, Rgb fill, Rgb edge) {
  body_ += "<circle cx=\"" + n(cx) + "\" cy=\"" + n(cy) + "\" r=\"" + n(r) + "\" fill=\"" + hex(fill) +
           "\" stroke=\"" + hex(edge) + "\" stroke-width=\"0.6\"/>\n";
}

void SvgCanvas::text(double x, double y, const std::string& s, const Font& f, Anchor anchor, double degrees,
                     Rgb colour) {
  const char* a = anchor == Anchor::start ? "start" : anchor == Anchor::middle ? "middle" : "end";
  body_ += "<text x=\"" + n(x) + "\" y=\"" + n(y) + "\" font-size=\"" + n(f.size) + "\" text-anchor=\"" + a + "\"";
  if (f.bold) body_ += " font-weight=\"bold\"";
  if (colour != kBlack) body_ += " fill=\"" + hex(colour) + "\"";
  if (degrees != 0) body_ += " transform=\"rotate(" + n(-degrees) + " " + n(x) + " " + n(y) + ")\"";
  body_ += ">" + html_escape(s) + "</text>\n";
}

void SvgCanvas::cells(double x, double y, double w, double h, int cols, int rows, const std::vector<Rgb>& rgb) {
  if (cols <= 0 || rows <= 0) return;
  body_ += "<image x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(w) + "\" height=\"" + n(h) +
           "\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" "
           "href=\"data:image/png;base64," +
           base64_encode(cells_png(cols, rows, rgb)) + "\"/>\n";
}

void SvgCanvas::clip(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(++clips_);
  body_ += "<clipPath id=\"" + id + "\"><rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(w) + "\" height=\"" +
           n(h) + "\"/></clipPath>\n<g clip-path=\"url(#" + id + ")\">\n";
  ++open_clips_;
}

void SvgCanvas::unclip() {
  if (open_clips_ == 0) return;
  body_ += "</g>\n";
  --open_clips_;
}

std::string SvgCanvas::finish() {
  while (open_clips_ > 0) unclip();
  return body_ + "</svg>\n";
}

}  // namespace plm::plot
