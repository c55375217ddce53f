#include "plot/label_placement.h"

#include <algorithm>
#include <limits>

namespace plm::plot {

double overlap(const Box& a, const Box& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return w > 0 && h > 0 ? w * h : 0.0;
}

namespace {

// How much of `b` is covered by the other labels, the points or lies outside.
double cost(const Box& b, const std::vector<Box>& taken, const Box& area) {
  double c = 0;
  for (const Box& t : taken) c += overlap(b, t);
  const double inside = overlap(b, area);
  c += 4 * ((b.x1 - b.x0) * (b.y1 - b.y0) - inside);  // outside the plot is worst: it gets cut off
  return c;
}

}  // namespace

std::vector<PlacedLabel> place_labels(const std::vector<Point>& at, const std::vector<std::string>& texts,
                                      const Font& font, double radius, const Box& area) {
  std::vector<Box> taken;
  for (const Point& p : at) taken.push_back({p.x - radius, p.y - radius, p.x + radius, p.y + radius});
  std::vector<PlacedLabel> out;
  const double h = cap_height(font), gap = radius + 2;
  for (size_t i = 0; i < at.size() && i < texts.size(); ++i) {
    const double w = text_width(texts[i], font);
    const Point p = at[i];
    // Right, left, above, below, then the four diagonals (x, y of the baseline start).
    const Point spots[8] = {{p.x + gap, p.y + h / 2},     {p.x - gap - w, p.y + h / 2}, {p.x - w / 2, p.y - gap},
                            {p.x - w / 2, p.y + gap + h}, {p.x + gap, p.y - gap},       {p.x - gap - w, p.y - gap},
                            {p.x + gap, p.y + gap + h},   {p.x - gap - w, p.y + gap + h}};
    PlacedLabel best{};
    double best_cost = std::numeric_limits<double>::infinity();
    for (const Point& s : spots) {
      const Box b{s.x - 1, s.y - h - 1, s.x + w + 1, s.y + 2};
      const double c = cost(b, taken, area);
      if (c < best_cost) best_cost = c, best = {s.x, s.y, b};
      if (c == 0) break;
    }
    taken.push_back(best.box);
    out.push_back(best);
  }
  return out;
}

}  // namespace plm::plot
