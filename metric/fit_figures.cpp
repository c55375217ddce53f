#include "metric/fit_figures.h"

#include <algorithm>
#include <cmath>

#include "plot/html.h"
#include "plot/ticks.h"

namespace plm {
const char* component_unit(Component k) { return k == Component::angles ? "rad" : k == Component::positions ? "m" : "m/s"; }

plot::Chart scatter_chart(const FitTable& t, const FitCell& c) {
  plot::Chart ch;
  ch.title = c.name + " (" + to_string(t.model) + " method)";
  // One range on both axes from 0, so the identity line is the diagonal.
  double top = 1.0;
  for (double v : c.predicted) top = std::max(top, v);
  for (double v : t.target) top = std::max(top, v);
  top = plot::nice_range(0.0, top).second;
  ch.x = {.label = "model prediction of D", .lo = 0.0, .hi = top};
  ch.y = {.label = "perceived D = 1 - chosen/shown", .lo = 0.0, .hi = top};
  ch.equal_aspect = true;
  plot::Points p;
  p.x = c.predicted, p.y = t.target;
  p.radius = 2.6;
  p.colour = plot::palette(0);
  p.legend = "walker pair";
  ch.points.push_back(p);
  ch.refs.push_back({plot::RefLine::identity, 0, {plot::kGrey, 1, 3}, "identity (perfect model)"});
  ch.notes.push_back("r = " + plot::fmt(c.pearson, "%.3f") + ", RMSE = " + plot::fmt(c.rmse, "%.3f") + ", " +
                     std::to_string(t.target.size()) + " pairs");
  ch.width = 400, ch.height = 300;
  return ch;
}

plot::Chart calibration_chart(const FitCell& c) {
  plot::Chart ch;
  ch.title = "Calibration of the choice model: " + c.name;
  ch.x = {.label = "predicted probability of the chosen pair", .lo = 0.0, .hi = 1.0};
  ch.y = {.label = "observed choice rate", .lo = 0.0, .hi = 1.0};
  ch.equal_aspect = true;
  plot::Line l;
  for (const auto& b : c.calibration)
    if (b[2] > 0) l.x.push_back(b[0]), l.y.push_back(b[1]);
  l.stroke = {plot::palette(1), 1.4, 0};
  l.markers = true;
  l.legend = "bins of predicted probability";
  ch.lines.push_back(l);
  ch.refs.push_back({plot::RefLine::identity, 0, {plot::kGrey, 1, 3}, "identity (calibrated)"});
  ch.width = 420, ch.height = 320;
  return ch;
}

plot::Chart weights_chart(const FitTable& t, const FitCell& c) {
  const int G = t.groups.group_count();
  const int K = static_cast<int>(c.components.size());
  plot::Chart ch;
  ch.title = "Weights of " + c.name + " (" + to_string(t.model) + " method)";
  std::vector<std::string> cats;
  for (int g = 0; g < G; ++g) {
    bool unidentified = false;
    for (int k = 0; k < K; ++k) {
      const size_t i = static_cast<size_t>(k) * G + g;
      unidentified |= i < c.not_identified.size() && c.not_identified[i];
    }
    cats.push_back(t.groups.names[g] + (unidentified ? " ?" : ""));
  }
  ch.x = {.label = "weight group", .categories = cats, .vertical_labels = G > 6};
  std::string unit = K == 1 ? std::string("per ") + component_unit(c.components[0]) : "per unit of each component";
  ch.y = {.label = "weight", .unit = unit, .include_zero = true};
  const double width = 0.8 / K;
  for (int k = 0; k < K; ++k) {
    plot::Bars b;
    b.width = width * 0.9;
    b.colour = plot::palette(k);
    b.legend = K > 1 ? std::string(to_string(c.components[k])) + " (" + component_unit(c.components[k]) + ")" : "weight";
    for (int g = 0; g < G; ++g) {
      const size_t i = static_cast<size_t>(k) * G + g;
      if (i < c.excluded.size() && c.excluded[i]) continue;  // left out: no bar
      b.x.push_back(g - 0.4 + width * (k + 0.5));
      b.height.push_back(c.w[i]);
      if (!c.w_interval.empty()) b.lo.push_back(c.w_interval[i][0]), b.hi.push_back(c.w_interval[i][1]);
    }
    ch.bars.push_back(b);
  }
  // Intervals of unidentified weights can be huge: cap the axis at 3x the largest weight.
  double top = 0;
  for (double w : c.w) top = std::max(top, w);
  for (const plot::Bars& b : ch.bars)
    for (double h : b.hi)
      if (top > 0 && h > 3 * top) ch.y.hi = 3 * top, ch.y.lo = 0.0;
  if (!c.w_interval.empty())
    ch.notes.push_back("bars: fitted weight; whiskers: bootstrap 95 % interval (" + std::to_string(t.bootstrap) + " resamples)");
  ch.notes.push_back("? = not identified; groups without a bar were left out");
  ch.width = 520, ch.height = 320;
  return ch;
}

}  // namespace plm
