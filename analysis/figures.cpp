#include "analysis/figures.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace plm::analysis {
namespace {

std::vector<std::string> in_order(const std::vector<std::string>& ids, const std::vector<int>& order) {
  std::vector<std::string> out;
  for (int i : order) out.push_back(ids[i]);
  return out;
}

// The dashed green threshold between ranks after_rank and after_rank + 1.
plot::RefLine threshold(plot::RefLine::Kind kind, int after_rank, const std::string& legend) {
  return {kind, after_rank + 0.5, {plot::kGreen, 1.6, 4}, legend};
}

}  // namespace

plot::Chart heatmap_figure(const Eigen::MatrixXd& D, const std::vector<std::string>& ids,
                           const std::vector<int>& order, int after_rank) {
  const int n = static_cast<int>(order.size());
  plot::Chart c;
  c.title = "Perceptual difference D in first-component order";
  c.x = {.label = "walker (first-component order)", .categories = in_order(ids, order), .vertical_labels = true};
  c.y = {.label = "walker (first-component order)", .categories = in_order(ids, order), .reversed = true};
  plot::CellGrid g{n, n, {}, 0.0, 1.0};
  for (int r = 0; r < n; ++r)
    for (int col = 0; col < n; ++col) g.values.push_back(D(order[r], order[col]));
  c.grid = g;
  c.colour_bar = plot::ColourBar{"D = 1 - chosen/shown (dark = similar)", ""};
  if (after_rank >= 0 && after_rank + 1 < n) {
    c.refs.push_back(threshold(plot::RefLine::vertical, after_rank, ""));
    c.refs.push_back(threshold(plot::RefLine::horizontal, after_rank, ""));
  }
  c.width = 560, c.height = 520;
  return c;
}

plot::Chart membership_figure(const Eigen::MatrixXd& M, const std::vector<std::string>& ids,
                              const std::vector<int>& order, int after_rank, const std::vector<std::string>& names) {
  const int n = static_cast<int>(order.size());
  plot::Chart c;
  c.title = "Fuzzy cluster membership (m = 2) along the first principal component";
  c.x = {.label = "walker (first-component order)", .categories = in_order(ids, order), .vertical_labels = n > 12};
  c.y = {.label = "membership", .unit = "share", .lo = 0.0, .hi = 1.0};
  for (int k = 0; k < std::min<int>(2, static_cast<int>(M.cols())); ++k) {
    plot::Line l;
    for (int r = 0; r < n; ++r) l.x.push_back(r), l.y.push_back(M(order[r], k));
    l.stroke = {plot::palette(k), 1.6, 0};
    l.markers = true;
    l.legend = "\"" + (k < static_cast<int>(names.size()) ? names[k] : "cluster " + std::to_string(k + 1)) + "\"";
    c.lines.push_back(l);
  }
  c.refs.push_back({plot::RefLine::horizontal, 0.5, {plot::kLightGrey, 0.8, 0}, ""});
  if (after_rank >= 0 && after_rank + 1 < n) c.refs.push_back(threshold(plot::RefLine::vertical, after_rank, "dividing line"));
  c.width = std::max(480, 26 * n + 200), c.height = 320;
  return c;
}

plot::Chart mds_figure(const Eigen::MatrixXd& X, const std::vector<std::string>& ids, const std::vector<int>& clusters,
                       const std::vector<std::string>& labels) {
  plot::Chart c;
  c.title = "Classical MDS map of D (2-D)";
  c.x = {.label = "MDS dimension 1", .unit = "D"};
  c.y = {.label = "MDS dimension 2", .unit = "D"};
  c.equal_aspect = true;
  // One series per (label, cluster): colour says the label, the marker the cluster.
  std::map<std::string, int> label_index;
  for (const auto& l : labels) label_index.emplace(l.empty() ? "no label" : l, 0);
  int k = 0;
  for (auto& [l, i] : label_index) i = k++;
  std::map<std::pair<std::string, int>, plot::Points> series;
  for (int i = 0; i < X.rows(); ++i) {
    const std::string l = i < static_cast<int>(labels.size()) && !labels[i].empty() ? labels[i] : "no label";
    const int cl = i < static_cast<int>(clusters.size()) ? clusters[i] : -1;
    plot::Points& p = series[{l, cl}];
    p.colour = plot::palette(label_index[l]);
    p.marker = cl == 1 ? plot::Marker::square : plot::Marker::circle;
    p.legend = l + ", cluster " + std::to_string(cl);
    p.x.push_back(X(i, 0)), p.y.push_back(X(i, 1)), p.labels.push_back(ids[i]);
  }
  for (auto& [key, p] : series) c.points.push_back(p);
  c.width = 560, c.height = 440;
  return c;
}

plot::Chart rt_histogram_figure(const std::vector<double>& rts) {
  plot::Chart c;
  c.title = "Response times of the counted trials (second click)";
  c.x = {.label = "response time", .unit = "s", .include_zero = true};
  c.y = {.label = "count", .unit = "trials", .include_zero = true, .integer = true};
  double mx = 1.0;
  for (double r : rts) mx = std::max(mx, r);
  // About 40 bins over [0, max], at least 50 ms wide.
  const double bin = std::max(0.05, mx / 40);
  const int nb = std::max(1, static_cast<int>(std::ceil(mx / bin)) + 1);
  std::vector<double> h(nb, 0);
  for (double r : rts) ++h[std::clamp(static_cast<int>(r / bin), 0, nb - 1)];
  plot::Bars b;
  for (int i = 0; i < nb; ++i) b.x.push_back((i + 0.5) * bin), b.height.push_back(h[i]);
  b.width = bin * 0.92;
  b.colour = plot::palette(0);
  c.bars.push_back(b);
  c.notes.push_back("n = " + std::to_string(rts.size()) + " trials, bins of " + std::to_string(static_cast<int>(std::lround(bin * 1000))) + " ms");
  c.width = 520, c.height = 300;
  return c;
}

plot::Chart coverage_figure(const Eigen::MatrixXi& shown) {
  std::map<int, int> pairs_by_count;
  int missing = 0, total = 0;
  for (int a = 0; a < shown.rows(); ++a)
    for (int b = a + 1; b < shown.cols(); ++b) {
      ++pairs_by_count[shown(a, b)], ++total;
      missing += shown(a, b) == 0;
    }
  plot::Chart c;
  c.title = "Pair coverage: how often each pair of walkers was shown";
  c.x = {.label = "times a pair was shown", .unit = "trials", .include_zero = true, .integer = true};
  c.y = {.label = "pairs", .include_zero = true, .integer = true};
  plot::Bars b;
  for (const auto& [count, pairs] : pairs_by_count) b.x.push_back(count), b.height.push_back(pairs);
  b.width = 0.8;
  b.colour = plot::palette(2);
  c.bars.push_back(b);
  c.notes.push_back(std::to_string(total) + " pairs, " + std::to_string(missing) + " never shown (missing)");
  c.width = 520, c.height = 300;
  return c;
}

}  // namespace plm::analysis
