#include "metric/report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "metric/motion_maps.h"
#include "metric/table_output.h"
#include "stimuli/png.h"

namespace plm {

namespace fs = std::filesystem;

std::vector<unsigned char> scatter_rgb(const std::vector<double>& x, const std::vector<double>& y, int w, int h) {
  std::vector<unsigned char> rgb(static_cast<size_t>(3) * w * h, 255);
  auto put = [&](int px, int py, unsigned char r, unsigned char g, unsigned char b) {
    if (px < 0 || py < 0 || px >= w || py >= h) return;
    unsigned char* p = &rgb[(static_cast<size_t>(py) * w + px) * 3];
    p[0] = r, p[1] = g, p[2] = b;
  };
  double lo = 0.0, hi = 1.0;
  for (double v : x) lo = std::min(lo, v), hi = std::max(hi, v);
  for (double v : y) lo = std::min(lo, v), hi = std::max(hi, v);
  const int m = 12;
  auto sx = [&](double v) { return m + static_cast<int>((v - lo) / (hi - lo) * (w - 2 * m)); };
  auto sy = [&](double v) { return h - 1 - m - static_cast<int>((v - lo) / (hi - lo) * (h - 2 * m)); };
  // Axes and the identity line (a perfect model lies on it).
  for (int i = m; i < w - m; ++i) put(i, h - 1 - m, 0, 0, 0);
  for (int i = m; i < h - m; ++i) put(m, i, 0, 0, 0);
  for (int i = 0; i < 400; ++i) {
    const double v = lo + (hi - lo) * i / 399.0;
    put(sx(v), sy(v), 170, 170, 170);
  }
  for (size_t k = 0; k < std::min(x.size(), y.size()); ++k)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) put(sx(x[k]) + dx, sy(y[k]) + dy, 30, 80, 200);
  return rgb;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

namespace {

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path, std::ios::binary);
  o << text;
  if (!o) return InputError{path, "", "cannot write file"};
  return Ok{};
}

std::string img_tag(const std::string& png, const std::string& title) {
  std::ifstream in(png, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return "<figure><img src=\"data:image/png;base64," + base64(ss.str()) + "\" alt=\"" + title + "\"><figcaption>" +
         title + "</figcaption></figure>";
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

}  // namespace

Status write_fit_outputs(const FitTable& t, const std::vector<WalkerFeatures>& features, const std::string& dir) {
  std::error_code ec;
  for (const std::string& d : {dir, dir + "/metrics", dir + "/figures", dir + "/figures/maps"}) {
    fs::create_directories(d, ec);
    if (ec) return InputError{d, "", "cannot create directory: " + ec.message()};
  }
  for (auto [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"table.md", table_markdown(t)}, {"table.csv", table_csv(t)}, {"table.txt", table_text(t)},
           {"table.json", table_json(t).dump(2) + "\n"}}) {
    Status s = write_text(dir + "/" + name, text);
    if (!s) return s;
  }
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>plm-fit report</title><style>"
          "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px}"
          "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}figure{display:inline-block;margin:4px}"
          "figcaption{font-size:11px;text-align:center}pre{font-size:11px}</style></head><body>";
  html << "<h1>plm-fit: perceptual metric fit</h1><p>" << t.pairs.size() << " pairs (" << t.missing_pairs
       << " missing), " << t.walkers.size() << " walkers, N = " << t.samples << " samples per cycle, "
       << t.options.starts << " starts, seed " << t.options.seed << ". Best by difference: <b>"
       << (t.cells.empty() ? "" : t.cells[t.best].name) << "</b>; best by cross-validated RMSE: <b>"
       << (t.cells.empty() ? "" : t.cells[t.best_cv].name) << "</b>.";
  if (t.noise_ceiling) html << " Noise ceiling (split-half, Spearman–Brown): " << *t.noise_ceiling << ".";
  html << "</p><h2>Table</h2><pre>" << html_escape(table_text(t)) << "</pre><h2>Predicted vs perceived</h2>";
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const FitCell& c = t.cells[i];
    Status s = t.metric(static_cast<int>(i)).save(dir + "/metrics/" + c.name + ".json");
    if (!s) return s;
    const std::string png = dir + "/figures/scatter-" + c.name + ".png";
    s = write_png_rgb(png, 200, 200, scatter_rgb(c.predicted, t.target, 200, 200));
    if (!s) return s;
    char cap[128];
    std::snprintf(cap, sizeof cap, "%s: r = %.3f, RMSE = %.4f", c.name.c_str(), c.pearson, c.rmse);
    html << img_tag(png, cap);
  }
  // Motion maps for the perceived most different and most similar pairs.
  if (!features.empty() && !t.pairs.empty()) {
    const auto hi = std::max_element(t.target.begin(), t.target.end()) - t.target.begin();
    const auto lo = std::min_element(t.target.begin(), t.target.end()) - t.target.begin();
    for (auto p : {hi, lo}) {
      const auto [a, b] = t.pairs[p];
      const std::string an = t.walkers.empty() ? std::to_string(a) : t.walkers[a];
      const std::string bn = t.walkers.empty() ? std::to_string(b) : t.walkers[b];
      const std::string sub = dir + "/figures/maps/" + an + "-" + bn;
      fs::create_directories(sub, ec);
      auto files = write_motion_maps(features[a], features[b], t.groups, sub);
      if (!files) return files.error();
      html << "<h2>Motion maps " << html_escape(an) << " vs " << html_escape(bn) << " (perceived " << t.target[p]
           << ")</h2><p>Rows: samples of " << html_escape(an) << "; columns: of " << html_escape(bn)
           << "; dark = similar; red = best phase.</p>";
      for (const MapFile& f : *files)
        html << img_tag(f.path, std::string(to_string(f.component)) + (f.group.empty() ? "" : " " + f.group));
    }
  }
  html << "</body></html>\n";
  return write_text(dir + "/report.html", html.str());
}

}  // namespace plm
