#include "plot/figure.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <fstream>
#include <limits>

#include "plot/cairo_canvas.h"
#include "plot/label_placement.h"
#include "plot/svg_canvas.h"
#include "plot/ticks.h"

namespace plm::plot {
namespace {

const Font kTitle{11, true}, kAxisTitle{9.5, false}, kTick{8.5, false}, kNote{8.5, false}, kLegend{8.5, false};
constexpr double kTickLength = 4, kPad = 8, kPngScale = 2;

bool categorical(const Axis& a) { return !a.categories.empty(); }

// The data range of one axis: x (dim 0) or y (dim 1) of every layer.
std::pair<double, double> data_range(const Chart& c, int dim) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto add = [&](double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (const Points& p : c.points)
    for (double v : dim == 0 ? p.x : p.y) add(v);
  for (const Line& l : c.lines)
    for (double v : dim == 0 ? l.x : l.y) add(v);
  for (const Bars& b : c.bars) {
    if (dim == 0) {
      for (double v : b.x) add(v - b.width / 2), add(v + b.width / 2);
    } else {
      add(0);
      for (double v : b.height) add(v);
      for (double v : b.lo) add(v);
      for (double v : b.hi) add(v);
    }
  }
  for (const RefLine& r : c.refs)
    if ((r.kind == RefLine::vertical && dim == 0) || (r.kind == RefLine::horizontal && dim == 1)) add(r.at);
  return {lo, hi};
}

// One axis's mapping from data to page.
struct Scale {
  double lo = 0, hi = 1;  // data
  double p0 = 0, p1 = 1;  // page position of lo and of hi
  double operator()(double v) const { return p0 + (v - lo) / (hi - lo) * (p1 - p0); }
};

std::pair<double, double> axis_range(const Chart& c, const Axis& a, int dim) {
  if (categorical(a)) return {-0.5, a.categories.size() - 0.5};
  auto [lo, hi] = data_range(c, dim);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (a.include_zero) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  if (!a.lo || !a.hi) std::tie(lo, hi) = nice_range(lo, hi, 5, a.integer);
  return {a.lo.value_or(lo), a.hi.value_or(hi)};
}

std::vector<Tick> axis_ticks(const Axis& a, double lo, double hi) {
  if (!categorical(a)) return nice_ticks(lo, hi, 5, a.integer);
  std::vector<Tick> t;
  for (size_t i = 0; i < a.categories.size(); ++i) t.push_back({static_cast<double>(i), a.categories[i]});
  return t;
}

double widest(const std::vector<Tick>& ticks, const Font& f) {
  double w = 0;
  for (const Tick& t : ticks) w = std::max(w, text_width(t.label, f));
  return w;
}

struct LegendEntry {
  enum Kind { marker, line, box } kind;
  Rgb colour;
  Marker shape = Marker::circle;
  Stroke stroke;
  std::string text;
};

std::vector<LegendEntry> legend_entries(const Chart& c) {
  std::vector<LegendEntry> e;
  for (const Points& p : c.points)
    if (!p.legend.empty()) e.push_back({LegendEntry::marker, p.colour, p.marker, {}, p.legend});
  for (const Line& l : c.lines)
    if (!l.legend.empty()) e.push_back({LegendEntry::line, l.stroke.colour, Marker::circle, l.stroke, l.legend});
  for (const Bars& b : c.bars)
    if (!b.legend.empty()) e.push_back({LegendEntry::box, b.colour, Marker::circle, {}, b.legend});
  for (const RefLine& r : c.refs)
    if (!r.legend.empty()) e.push_back({LegendEntry::line, r.stroke.colour, Marker::circle, r.stroke, r.legend});
  return e;
}

// Where everything goes on the page.
struct Layout {
  double width, height;        // page
  double x0, y0, w, h;         // plot area
  Scale sx, sy;
  std::vector<Tick> xt, yt;
  std::vector<LegendEntry> legend;
  bool legend_below = false;   // one row under the x axis title (charts with a colour bar)
  double legend_x = 0, bar_x = 0;
  double xtitle_y = 0;         // baseline of the x axis title
};

Layout layout(const Chart& c) {
  Layout L;
  L.legend = legend_entries(c);
  auto [xlo, xhi] = axis_range(c, c.x, 0);
  auto [ylo, yhi] = axis_range(c, c.y, 1);
  L.xt = axis_ticks(c.x, xlo, xhi);
  L.yt = axis_ticks(c.y, ylo, yhi);
  const double line = 1.3;
  const double left = kPad + kAxisTitle.size * line + widest(L.yt, kTick) + kTickLength + 4;
  const double xtick_h = c.x.vertical_labels ? widest(L.xt, kTick) : kTick.size * line;
  L.legend_below = c.colour_bar && !L.legend.empty();
  const double bottom = kTickLength + 3 + xtick_h + 4 + kAxisTitle.size * line + kPad + (L.legend_below ? 16 : 0);
  const double top = kPad + kTitle.size * line + 6;
  double right = kPad + 6;
  double legend_w = 0;
  for (const LegendEntry& e : L.legend) legend_w = std::max(legend_w, 22 + text_width(e.text, kLegend));
  if (legend_w > 0 && !L.legend_below) right += legend_w + 14;
  if (c.colour_bar) right += 12 + kTickLength + 30 + kAxisTitle.size * line + 8;
  L.width = c.width, L.height = c.height;
  L.x0 = left, L.y0 = top, L.w = c.width - left - right, L.h = c.height - top - bottom;
  if (c.grid) {
    // Square cells: the plot area shrinks to fit, the page to the plot area.
    const double cell = std::min(L.w / std::max(1, c.grid->cols), L.h / std::max(1, c.grid->rows));
    L.w = cell * c.grid->cols, L.h = cell * c.grid->rows;
    L.width = left + L.w + right, L.height = top + L.h + bottom;
  }
  if (c.equal_aspect && !categorical(c.x) && !categorical(c.y)) {
    // Widen the range of the axis that has room, so a data unit is equally long on both.
    const double ux = (xhi - xlo) / L.w, uy = (yhi - ylo) / L.h;
    if (ux > uy) {
      const double mid = (ylo + yhi) / 2, half = ux * L.h / 2;
      ylo = mid - half, yhi = mid + half;
      L.yt = nice_ticks(ylo, yhi, 5, c.y.integer);
    } else {
      const double mid = (xlo + xhi) / 2, half = uy * L.w / 2;
      xlo = mid - half, xhi = mid + half;
      L.xt = nice_ticks(xlo, xhi, 5, c.x.integer);
    }
  }
  L.sx = {xlo, xhi, L.x0, L.x0 + L.w};
  L.sy = c.y.reversed ? Scale{ylo, yhi, L.y0, L.y0 + L.h} : Scale{ylo, yhi, L.y0 + L.h, L.y0};
  L.bar_x = L.x0 + L.w + 14;
  L.xtitle_y = L.y0 + L.h + kTickLength + 3 + xtick_h + 4 + kAxisTitle.size;
  L.legend_x = L.x0 + L.w + (c.colour_bar ? 12 + kTickLength + 30 + kAxisTitle.size * line + 22 : 14);
  return L;
}

void draw_axes(Canvas& cv, const Chart& c, const Layout& L) {
  const Stroke axis{kBlack, 0.8, 0};
  cv.rect_outline(L.x0, L.y0, L.w, L.h, axis);
  for (const Tick& t : L.xt) {
    const double x = L.sx(t.value);
    cv.polyline({{x, L.y0 + L.h}, {x, L.y0 + L.h + kTickLength}}, axis);
    if (c.x.vertical_labels)
      cv.text(x + cap_height(kTick) / 2, L.y0 + L.h + kTickLength + 3, t.label, kTick, Anchor::end, 90, kBlack);
    else
      cv.text(x, L.y0 + L.h + kTickLength + 3 + cap_height(kTick), t.label, kTick, Anchor::middle, 0, kBlack);
  }
  for (const Tick& t : L.yt) {
    const double y = L.sy(t.value);
    cv.polyline({{L.x0 - kTickLength, y}, {L.x0, y}}, axis);
    cv.text(L.x0 - kTickLength - 3, y + cap_height(kTick) / 2, t.label, kTick, Anchor::end, 0, kBlack);
  }
  cv.text(L.x0 + L.w / 2, L.xtitle_y, c.x.title(), kAxisTitle, Anchor::middle, 0, kBlack);
  cv.text(kPad + kAxisTitle.size, L.y0 + L.h / 2, c.y.title(), kAxisTitle, Anchor::middle, 90, kBlack);
  cv.text(L.x0, kPad + kTitle.size, c.title, kTitle, Anchor::start, 0, kBlack);
}

void draw_grid(Canvas& cv, const CellGrid& g, const Layout& L) {
  std::vector<Rgb> rgb;
  for (double v : g.values) rgb.push_back(std::isnan(v) ? kLightGrey : viridis((v - g.lo) / (g.hi - g.lo)));
  cv.cells(L.x0, L.y0, L.w, L.h, g.cols, g.rows, rgb);
  // Missing cells: a cross, so they are never read as a colour of the scale.
  const double cw = L.w / g.cols, ch = L.h / g.rows;
  for (int r = 0; r < g.rows; ++r)
    for (int col = 0; col < g.cols; ++col)
      if (std::isnan(g.values[static_cast<size_t>(r) * g.cols + col])) {
        const double x = L.x0 + col * cw, y = L.y0 + r * ch, m = std::min(cw, ch) * 0.2;
        cv.polyline({{x + m, y + m}, {x + cw - m, y + ch - m}}, {kGrey, 0.7, 0});
        cv.polyline({{x + cw - m, y + m}, {x + m, y + ch - m}}, {kGrey, 0.7, 0});
      }
}

void draw_colour_bar(Canvas& cv, const Chart& c, const Layout& L) {
  const CellGrid& g = *c.grid;
  std::vector<Rgb> ramp;
  for (int i = 0; i < 256; ++i) ramp.push_back(viridis(1.0 - i / 255.0));
  const double x = L.bar_x, w = 12;
  cv.cells(x, L.y0, w, L.h, 1, 256, ramp);
  cv.rect_outline(x, L.y0, w, L.h, {kBlack, 0.6, 0});
  const Scale s{g.lo, g.hi, L.y0 + L.h, L.y0};
  double widest_tick = 0;
  for (const Tick& t : nice_ticks(g.lo, g.hi, 5)) {
    if (t.value < std::min(g.lo, g.hi) - 1e-12 || t.value > std::max(g.lo, g.hi) + 1e-12) continue;
    const double y = s(t.value);
    cv.polyline({{x + w, y}, {x + w + kTickLength, y}}, {kBlack, 0.6, 0});
    cv.text(x + w + kTickLength + 2, y + cap_height(kTick) / 2, t.label, kTick, Anchor::start, 0, kBlack);
    widest_tick = std::max(widest_tick, text_width(t.label, kTick));
  }
  cv.text(x + w + kTickLength + 2 + std::max(widest_tick, 22.0) + 4 + kAxisTitle.size, L.y0 + L.h / 2,
          c.colour_bar->title(), kAxisTitle, Anchor::middle, 90, kBlack);
}

void draw_marker(Canvas& cv, double x, double y, double r, Marker m, Rgb colour) {
  if (m == Marker::circle) {
    cv.circle(x, y, r, colour, kWhite);
  } else {
    cv.rect(x - r, y - r, 2 * r, 2 * r, colour);
    cv.rect_outline(x - r, y - r, 2 * r, 2 * r, {kWhite, 0.6, 0});
  }
}

void draw_layers(Canvas& cv, const Chart& c, const Layout& L) {
  cv.clip(L.x0, L.y0, L.w, L.h);
  for (const Bars& b : c.bars) {
    for (size_t i = 0; i < b.x.size() && i < b.height.size(); ++i) {
      const double xa = L.sx(b.x[i] - b.width / 2), xb = L.sx(b.x[i] + b.width / 2);
      const double ya = L.sy(0), yb = L.sy(b.height[i]);
      cv.rect(std::min(xa, xb), std::min(ya, yb), std::fabs(xb - xa), std::fabs(yb - ya), b.colour);
    }
    for (size_t i = 0; i < b.x.size() && i < b.lo.size() && i < b.hi.size(); ++i) {
      if (!std::isfinite(b.lo[i]) || !std::isfinite(b.hi[i])) continue;
      const double x = L.sx(b.x[i]), cap = std::fabs(L.sx(b.width / 4) - L.sx(0));
      const Stroke s{kBlack, 0.8, 0};
      cv.polyline({{x, L.sy(b.lo[i])}, {x, L.sy(b.hi[i])}}, s);
      cv.polyline({{x - cap, L.sy(b.lo[i])}, {x + cap, L.sy(b.lo[i])}}, s);
      cv.polyline({{x - cap, L.sy(b.hi[i])}, {x + cap, L.sy(b.hi[i])}}, s);
    }
  }
  for (const RefLine& r : c.refs) {
    if (r.kind == RefLine::vertical) cv.polyline({{L.sx(r.at), L.y0}, {L.sx(r.at), L.y0 + L.h}}, r.stroke);
    else if (r.kind == RefLine::horizontal) cv.polyline({{L.x0, L.sy(r.at)}, {L.x0 + L.w, L.sy(r.at)}}, r.stroke);
    else {
      const double lo = std::min(L.sx.lo, L.sy.lo), hi = std::max(L.sx.hi, L.sy.hi);
      cv.polyline({{L.sx(lo), L.sy(lo)}, {L.sx(hi), L.sy(hi)}}, r.stroke);
    }
  }
  for (const Line& l : c.lines) {
    std::vector<Point> pts;
    for (size_t i = 0; i < l.x.size() && i < l.y.size(); ++i) pts.push_back({L.sx(l.x[i]), L.sy(l.y[i])});
    cv.polyline(pts, l.stroke);
    if (l.markers)
      for (const Point& p : pts) cv.circle(p.x, p.y, 2.5, l.stroke.colour, kWhite);
  }
  cv.unclip();
  // Points and their labels are not clipped: the labels are placed inside the plot.
  std::vector<Point> all;
  std::vector<std::string> texts;
  for (const Points& p : c.points)
    for (size_t i = 0; i < p.x.size() && i < p.y.size(); ++i) {
      all.push_back({L.sx(p.x[i]), L.sy(p.y[i])});
      texts.push_back(i < p.labels.size() ? p.labels[i] : "");
      draw_marker(cv, all.back().x, all.back().y, p.radius, p.marker, p.colour);
    }
  const std::vector<PlacedLabel> placed =
      place_labels(all, texts, kTick, c.points.empty() ? 3.5 : c.points[0].radius, {L.x0, L.y0, L.x0 + L.w, L.y0 + L.h});
  for (size_t i = 0; i < placed.size(); ++i)
    if (!texts[i].empty()) cv.text(placed[i].x, placed[i].y, texts[i], kTick, Anchor::start, 0, kBlack);
}

void draw_notes(Canvas& cv, const Chart& c, const Layout& L) {
  double y = L.y0 + 6 + cap_height(kNote);
  for (const std::string& n : c.notes) {
    cv.rect(L.x0 + 4, y - cap_height(kNote) - 2, text_width(n, kNote) + 6, kNote.size + 3, kWhite);
    cv.text(L.x0 + 7, y, n, kNote, Anchor::start, 0, kBlack);
    y += kNote.size * 1.4;
  }
}

void draw_legend(Canvas& cv, const Layout& L) {
  double y = L.legend_below ? L.xtitle_y + 8 : L.y0 + 6;
  double x = L.legend_below ? L.x0 : L.legend_x;
  for (const LegendEntry& e : L.legend) {
    const double mid = y + 4;
    if (e.kind == LegendEntry::marker) draw_marker(cv, x + 8, mid, 3.5, e.shape, e.colour);
    else if (e.kind == LegendEntry::box) cv.rect(x + 2, mid - 4, 12, 8, e.colour);
    else cv.polyline({{x, mid}, {x + 16, mid}}, e.stroke);
    cv.text(x + 22, mid + cap_height(kLegend) / 2, e.text, kLegend, Anchor::start, 0, kBlack);
    if (L.legend_below) x += 22 + text_width(e.text, kLegend) + 14;
    else y += kLegend.size * 1.6;
  }
}

void draw(Canvas& cv, const Chart& c, const Layout& L) {
  if (c.grid) draw_grid(cv, *c.grid, L);
  draw_layers(cv, c, L);
  draw_axes(cv, c, L);
  if (c.grid && c.colour_bar) draw_colour_bar(cv, c, L);
  draw_notes(cv, c, L);
  draw_legend(cv, L);
}

}  // namespace

std::string missing_labels(const Chart& c) {
  if (c.title.empty()) return "a figure needs a title";
  if (c.x.label.empty()) return "figure '" + c.title + "' has no x axis label";
  if (c.y.label.empty()) return "figure '" + c.title + "' has no y axis label";
  if (c.grid && (!c.colour_bar || c.colour_bar->label.empty()))
    return "figure '" + c.title + "' shows values as colour but has no colour bar label";
  if (c.grid && static_cast<size_t>(c.grid->rows) * c.grid->cols != c.grid->values.size())
    return "figure '" + c.title + "' has a cell grid of the wrong size";
  return "";
}

Result<RenderedFigure> render(const Chart& c) {
  if (std::string m = missing_labels(c); !m.empty()) return InputError{"", "", m};
  const Layout L = layout(c);
  if (L.w < 20 || L.h < 20) return InputError{"", "", "figure '" + c.title + "' leaves no room for its plot"};
  RenderedFigure f;
  f.width = L.width, f.height = L.height;
  SvgCanvas svg(L.width, L.height, c.title);
  draw(svg, c, L);
  f.svg = svg.finish();
  f.pdf = cairo_render(CairoFormat::pdf, L.width, L.height, 1, [&](Canvas& cv) { draw(cv, c, L); });
  f.png = cairo_render(CairoFormat::png, L.width, L.height, kPngScale, [&](Canvas& cv) { draw(cv, c, L); });
  return f;
}

Result<RenderedFigure> write_figure(const Chart& c, const std::string& stem) {
  auto f = render(c);
  if (!f) return InputError{stem, "", f.error().message};
  for (const auto& [ext, bytes] : {std::pair<const char*, const std::string*>{".svg", &f->svg},
                                   {".pdf", &f->pdf}, {".png", &f->png}}) {
    std::ofstream out(stem + ext, std::ios::binary);
    out.write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
    out.close();
    if (!out) return InputError{stem + ext, "", "cannot write file"};
  }
  return f;
}

}  // namespace plm::plot
