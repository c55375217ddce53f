#include "analysis/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "stimuli/png.h"

namespace plm::analysis {
namespace {

const Rgb kWhite{255, 255, 255}, kBlack{20, 20, 20}, kGrey{150, 150, 150}, kLight{225, 225, 225};
const Rgb kGreen{0, 170, 60}, kBlue{40, 90, 200}, kRed{210, 50, 50};
const Rgb kCluster[2] = {kBlue, kRed};

void centred_text(Image& im, int cx, int y, const std::string& s, Rgb c, int scale = 1) {
  draw_text(im, cx - text_width(s, scale) / 2, y, s, c, scale);
}

}  // namespace

Image heatmap_figure(const Eigen::MatrixXd& D, const std::vector<std::string>& ids,
                     const std::vector<int>& order, int after_rank) {
  const int n = static_cast<int>(order.size());
  const int cell = std::clamp(640 / std::max(1, n), 8, 40);
  // Labels at double size when the cells leave room for them.
  const int ls = cell >= 20 ? 2 : 1;
  int label_w = 0;
  for (const auto& id : ids) label_w = std::max(label_w, text_width(id, ls));
  const int left = label_w + 16, top = 40 + label_w + 10, bar = 24;
  const int W = left + n * cell + 40 + bar + 50, H = top + n * cell + 40;
  Image im = make_image(W, H, kWhite);
  draw_text(im, left, 10, "Perceptual difference D in first-component order (dark = similar)", kBlack, 2);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double d = D(order[r], order[c]);
      const int x = left + c * cell, y = top + r * cell;
      if (d == d) {
        fill_rect(im, x, y, x + cell, y + cell, plm::colormap(d));
      } else {
        // Missing: never shown together; grey with a cross, not a colour of the scale.
        fill_rect(im, x, y, x + cell, y + cell, kLight);
        draw_line(im, x + 2, y + 2, x + cell - 3, y + cell - 3, kGrey);
        draw_line(im, x + cell - 3, y + 2, x + 2, y + cell - 3, kGrey);
      }
    }
  for (int r = 0; r < n; ++r) {
    const std::string& s = ids[order[r]];
    draw_text(im, left - 6 - text_width(s, ls), top + r * cell + cell / 2 - 4 * ls, s, kBlack, ls);
    draw_text_vertical(im, left + r * cell + cell / 2 - 4 * ls, top - 6, s, kBlack, ls);
  }
  if (after_rank >= 0 && after_rank + 1 < n) {
    // The cluster threshold: between ranks after_rank and after_rank + 1, both axes.
    const double p = (after_rank + 1) * cell;
    draw_line(im, left + p, top - 2, left + p, top + n * cell + 2, kGreen, 3, 8);
    draw_line(im, left - 2, top + p, left + n * cell + 2, top + p, kGreen, 3, 8);
  }
  // Colour bar: 0 (similar) at the bottom, 1 (different) at the top.
  const int bx = left + n * cell + 30, bh = n * cell;
  for (int y = 0; y < bh; ++y) fill_rect(im, bx, top + y, bx + bar, top + y + 1, plm::colormap(1.0 - double(y) / (bh - 1)));
  draw_text(im, bx + bar + 4, top, "1", kBlack, 2);
  draw_text(im, bx + bar + 4, top + bh - 14, "0", kBlack, 2);
  draw_text(im, bx - 4, top + bh + 10, "D", kBlack, 2);
  return im;
}

Image membership_figure(const Eigen::MatrixXd& M, const std::vector<std::string>& ids,
                        const std::vector<int>& order, int after_rank, const std::vector<std::string>& names) {
  const int n = static_cast<int>(order.size());
  const int left = 70, top = 50, pw = std::max(400, n * 36), ph = 300;
  Image im = make_image(left + pw + 30, top + ph + 90, kWhite);
  draw_text(im, left, 10, "Cluster membership (fuzzy, m = 2) along the first principal component", kBlack, 2);
  for (int g = 0; g <= 4; ++g) {
    const int y = top + ph - g * ph / 4;
    draw_line(im, left, y, left + pw, y, kLight);
    const std::string t = std::to_string(g * 25) + "%";
    draw_text(im, left - 8 - text_width(t, 2), y - 7, t, kBlack, 2);
  }
  auto px = [&](int r) { return left + (r + 0.5) * pw / std::max(1, n); };
  auto py = [&](double u) { return top + ph - u * ph; };
  if (after_rank >= 0 && after_rank + 1 < n) {
    const double x = 0.5 * (px(after_rank) + px(after_rank + 1));
    draw_line(im, x, top, x, top + ph, kGreen, 3);
  }
  int legend_x = left + 10;
  for (int k = 0; k < std::min<int>(2, static_cast<int>(M.cols())); ++k) {
    for (int r = 0; r + 1 < n; ++r)
      draw_line(im, px(r), py(M(order[r], k)), px(r + 1), py(M(order[r + 1], k)), kCluster[k], 2);
    for (int r = 0; r < n; ++r) fill_disc(im, px(r), py(M(order[r], k)), 4, kCluster[k]);
    const std::string name = k < static_cast<int>(names.size()) ? names[k] : "cluster " + std::to_string(k + 1);
    // Legend entries side by side, each as wide as its text.
    const std::string entry = "\"" + name + "\" membership";
    fill_rect(im, legend_x, top + ph + 62, legend_x + 14, top + ph + 72, kCluster[k]);
    draw_text(im, legend_x + 20, top + ph + 60, entry, kBlack, 2);
    legend_x += 20 + text_width(entry, 2) + 30;
  }
  draw_line(im, left, top + ph, left + pw, top + ph, kBlack);
  draw_line(im, left, top, left, top + ph, kBlack);
  for (int r = 0; r < n; ++r)
    centred_text(im, static_cast<int>(px(r)), top + ph + 8 + (r % 2) * 16, ids[order[r]], kBlack, pw / std::max(1, n) >= 30 ? 2 : 1);
  return im;
}

Image mds_figure(const Eigen::MatrixXd& X, const std::vector<std::string>& ids, const std::vector<int>& clusters,
                 const std::vector<std::string>& labels) {
  const int n = static_cast<int>(X.rows());
  const int S = 560, pad = 60;
  Image im = make_image(S + 2 * pad, S + 2 * pad, kWhite);
  draw_text(im, pad, 10, "Classical MDS map (2-D)", kBlack, 2);
  double lo = 0, hi = 0;
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 2; ++c) lo = std::min(lo, X(i, c)), hi = std::max(hi, X(i, c));
  const double span = std::max(1e-9, hi - lo);
  // One scale for both axes so distances on the map are not distorted.
  auto sx = [&](double v) { return pad + (v - lo) / span * S; };
  auto sy = [&](double v) { return pad + S - (v - lo) / span * S; };
  fill_rect(im, pad, pad, pad + S + 1, pad + 1, kLight);
  fill_rect(im, pad, pad + S, pad + S + 1, pad + S + 1, kLight);
  fill_rect(im, pad, pad, pad + 1, pad + S + 1, kLight);
  fill_rect(im, pad + S, pad, pad + S + 1, pad + S + 1, kLight);
  draw_line(im, sx(0), pad, sx(0), pad + S, kLight);
  draw_line(im, pad, sy(0), pad + S, sy(0), kLight);
  for (int i = 0; i < n; ++i) {
    const Rgb c = i < static_cast<int>(clusters.size()) && clusters[i] >= 0 && clusters[i] < 2 ? kCluster[clusters[i]] : kGrey;
    fill_disc(im, sx(X(i, 0)), sy(X(i, 1)), 6, c);
    std::string s = ids[i];
    if (i < static_cast<int>(labels.size()) && !labels[i].empty()) s += " (" + labels[i] + ")";
    draw_text(im, static_cast<int>(sx(X(i, 0))) + 9, static_cast<int>(sy(X(i, 1))) - 5, s, kBlack);
  }
  draw_text(im, pad, pad + S + 20, "colour = k-means cluster; text = walker id (label)", kBlack);
  return im;
}

Image rt_histogram_figure(const std::vector<double>& rts) {
  const int left = 60, top = 50, pw = 600, ph = 260;
  Image im = make_image(left + pw + 30, top + ph + 60, kWhite);
  draw_text(im, left, 10, "Response times of counted trials (second click, seconds)", kBlack, 2);
  double mx = 1.0;
  for (double r : rts) mx = std::max(mx, r);
  // About 40 bins over [0, max], at least 50 ms wide.
  const double bin = std::max(0.05, mx / 40);
  const int nb = std::max(1, static_cast<int>(std::ceil(mx / bin)) + 1);
  std::vector<int> h(nb, 0);
  for (double r : rts) ++h[std::clamp(static_cast<int>(r / bin), 0, nb - 1)];
  const int hm = std::max(1, *std::max_element(h.begin(), h.end()));
  const double bw = static_cast<double>(pw) / nb;
  for (int b = 0; b < nb; ++b) {
    const int y = top + ph - static_cast<int>(static_cast<double>(h[b]) / hm * ph);
    fill_rect(im, left + static_cast<int>(b * bw) + 1, y, left + static_cast<int>((b + 1) * bw), top + ph, kBlue);
  }
  draw_line(im, left, top + ph, left + pw, top + ph, kBlack);
  draw_line(im, left, top, left, top + ph, kBlack);
  const int step = std::max(1, static_cast<int>(std::ceil(mx / 10)));
  for (int s = 0; s <= static_cast<int>(mx); s += step) {
    const int x = left + static_cast<int>(s / bin * bw);
    draw_line(im, x, top + ph, x, top + ph + 5, kBlack);
    centred_text(im, x, top + ph + 8, std::to_string(s) + " s", kBlack);
  }
  draw_text(im, left - 6 - text_width(std::to_string(hm)), top - 4, std::to_string(hm), kBlack);
  draw_text(im, left - 20, top + ph - 4, "0", kBlack);
  draw_text(im, left + pw / 2 - 60, top + ph + 28, "n = " + std::to_string(rts.size()) + " trials", kBlack);
  return im;
}

}  // namespace plm::analysis
