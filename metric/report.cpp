#include "metric/report.h"

#include <algorithm>
#include <cstdio>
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

namespace {

// Table files and metric files of one method: the paper's under the historical
// names (table.*, metrics/<cell>.json), the choice model's beside them
// (choice-table.*, metrics/choice/<cell>.json).
Status write_method_files(const FitTable& t, const std::string& dir) {
  const bool choice = t.model == FitModel::choice;
  const std::string stem = choice ? "choice-table" : "table";
  const std::string metrics = dir + (choice ? "/metrics/choice" : "/metrics");
  std::error_code ec;
  fs::create_directories(metrics, ec);
  if (ec) return InputError{metrics, "", "cannot create directory: " + ec.message()};
  for (auto [name, text] : std::vector<std::pair<std::string, std::string>>{
           {".md", table_markdown(t)}, {".csv", table_csv(t)}, {".txt", table_text(t)},
           {".json", table_json(t).dump(2) + "\n"}}) {
    Status s = write_text(dir + "/" + stem + name, text);
    if (!s) return s;
  }
  for (size_t i = 0; i < t.cells.size(); ++i) {
    Status s = t.metric(static_cast<int>(i)).save(metrics + "/" + t.cells[i].name + ".json");
    if (!s) return s;
  }
  return Ok{};
}

std::string num(double x, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

// One row per cell, both methods side by side where both ran.
std::string side_by_side(const FitTable* d, const FitTable* c) {
  const FitTable& any = d ? *d : *c;
  std::ostringstream h;
  h << "<table><tr><th></th>";
  if (d) h << "<th colspan=\"4\">difference method (fit of D)</th>";
  if (c) h << "<th colspan=\"9\">choice method (fit of each trial's choice)</th>";
  h << "</tr><tr><th>cell</th>";
  if (d) h << "<th>difference</th><th>CV RMSE</th><th>Δ CV RMSE [95 %]</th><th>r (D)</th>";
  if (c) h << "<th>NLL</th><th>AIC</th><th>CV NLL / trial</th><th>Δ CV NLL [95 %]</th><th>accuracy</th><th>CV accuracy</th><th>lapse</th><th>r (D)</th><th>ρ (D)</th>";
  h << "</tr>";
  for (size_t i = 0; i < any.cells.size(); ++i) {
    const std::string name = any.cells[i].name;
    h << "<tr><td style=\"text-align:left\">" << html_escape(name) << "</td>";
    if (d) {
      const FitCell& x = d->cells[i];
      const bool best = static_cast<int>(i) == d->best;
      h << "<td>" << (best ? "<b>" : "") << num(x.difference, "%.3f") << (best ? "</b>" : "") << "</td><td>"
        << num(x.cv_rmse, "%.4f") << "</td><td>" << num(x.delta, "%+.4f") << " [" << num(x.delta_interval[0], "%+.4f")
        << ", " << num(x.delta_interval[1], "%+.4f") << "]</td><td>" << num(x.pearson, "%.3f") << "</td>";
    }
    if (c) {
      const FitCell& x = c->cells[i];
      const bool best = static_cast<int>(i) == c->best;
      h << "<td>" << num(x.nll, "%.1f") << "</td><td>" << (best ? "<b>" : "") << num(x.aic, "%.1f")
        << (best ? "</b>" : "") << "</td><td>" << num(x.cv_nll, "%.4f") << " ± " << num(x.cv_nll_se, "%.4f")
        << "</td><td>" << num(x.delta, "%+.4f") << " [" << num(x.delta_interval[0], "%+.4f") << ", "
        << num(x.delta_interval[1], "%+.4f") << "]</td><td>" << num(x.accuracy, "%.3f") << "</td><td>"
        << num(x.cv_accuracy, "%.3f") << "</td><td>" << num(x.lapse, "%.3f") << (x.lapse_at_bound ? " (at bound)" : "")
        << "</td><td>" << num(x.pearson, "%.3f") << "</td><td>" << num(x.spearman, "%.3f") << "</td>";
    }
    h << "</tr>";
  }
  h << "</table>";
  return h.str();
}

// Calibration of the choice model: predicted probability bins (x) against the
// observed choice rate (y); a calibrated model lies on the identity line.
Status calibration_figure(const FitCell& c, const std::string& png) {
  std::vector<double> x, y;
  for (const auto& b : c.calibration)
    if (b[2] > 0) x.push_back(b[0]), y.push_back(b[1]);
  return write_png_rgb(png, 240, 240, scatter_rgb(x, y, 240, 240));
}

}  // namespace

Status write_fit_outputs(const std::vector<const FitTable*>& tables, const std::vector<WalkerFeatures>& features,
                         const std::string& dir) {
  std::error_code ec;
  for (const std::string& d : {dir, dir + "/metrics", dir + "/figures", dir + "/figures/maps"}) {
    fs::create_directories(d, ec);
    if (ec) return InputError{d, "", "cannot create directory: " + ec.message()};
  }
  const FitTable* diff = nullptr;
  const FitTable* choice = nullptr;
  for (const FitTable* t : tables) (t->model == FitModel::choice ? choice : diff) = t;
  if (!diff && !choice) return InputError{dir, "", "nothing to write"};
  for (const FitTable* t : tables) {
    Status s = write_method_files(*t, dir);
    if (!s) return s;
  }
  const FitTable& t = diff ? *diff : *choice;
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>plm-fit report</title><style>"
          "body{font-family:sans-serif;margin:2em;max-width:80em}table{border-collapse:collapse;font-size:12px}"
          "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}figure{display:inline-block;margin:4px}"
          "figcaption{font-size:11px;text-align:center}pre{font-size:11px;overflow-x:auto}</style></head><body>";
  html << "<h1>plm-fit: perceptual metric fit</h1><p>" << t.walkers.size() << " walkers, " << t.pairs.size()
       << " pairs (" << t.missing_pairs << " missing), N = " << t.samples << " samples per cycle.";
  if (diff)
    html << " <b>Difference method</b> (the paper's: least squares on D = 1 − chosen/shown): best by difference <b>"
         << html_escape(diff->cells[diff->best].name) << "</b>, by cross-validated RMSE <b>"
         << html_escape(diff->cells[diff->best_cv].name) << "</b>.";
  if (choice) {
    html << " <b>Choice method</b> (maximum likelihood of each trial's chosen pair): " << choice->trials
         << " trials of " << choice->participants << " participants; best by AIC <b>"
         << html_escape(choice->cells[choice->best].name) << "</b>, by participant-held-out NLL <b>"
         << html_escape(choice->cells[choice->best_cv].name) << "</b>. Chance: NLL " << num(choice->chance_nll, "%.4f")
         << " per trial, accuracy " << num(1.0 / 6.0, "%.3f");
    if (choice->agreement_ceiling)
      html << "; the participants' own agreement (the others' favourite pair chosen) " << num(*choice->agreement_ceiling, "%.3f");
    html << ".";
  }
  if (t.noise_ceiling) html << " Noise ceiling of D (split-half, Spearman–Brown): " << num(*t.noise_ceiling, "%.3f") << ".";
  html << "</p><p>Δ compares each cell with the held-out best, with a 95 % bootstrap interval (walkers for the "
          "difference method, participants for the choice method): an interval containing 0 is no real difference. "
          "Weights marked <code>?</code> are not identified (bootstrap interval wider than "
       << num(kNotIdentifiedFactor, "%.0f")
       << "× the weight); <code>out</code> groups carry no difference between walkers and were left out; "
          "“at bound” marks a parameter at the edge of its search range.</p>";
  html << "<h2>Both methods, cell by cell</h2>" << side_by_side(diff, choice);
  for (const FitTable* m : {diff, choice}) {
    if (!m) continue;
    html << "<h2>" << (m == choice ? "Choice method" : "Difference method") << ": table and weights</h2><pre>"
         << html_escape(table_text(*m)) << "</pre>";
  }
  if (choice && !choice->cells.empty()) {
    const FitCell& b = choice->cells[choice->best];
    const std::string png = dir + "/figures/calibration-" + b.name + ".png";
    Status s = calibration_figure(b, png);
    if (!s) return s;
    html << "<h2>Calibration of the choice model</h2>"
         << img_tag(png, b.name + ": predicted choice probability (x, ten bins) vs observed choice rate (y)");
  }
  html << "<h2>Predicted vs perceived D</h2>";
  for (const FitTable* m : {diff, choice}) {
    if (!m) continue;
    for (const FitCell& c : m->cells) {
      const std::string png = dir + "/figures/scatter-" + std::string(m == choice ? "choice-" : "") + c.name + ".png";
      Status s = write_png_rgb(png, 200, 200, scatter_rgb(c.predicted, m->target, 200, 200));
      if (!s) return s;
      char cap[160];
      std::snprintf(cap, sizeof cap, "%s (%s): x model, y D; r = %.3f, RMSE = %.4f", c.name.c_str(),
                    to_string(m->model), c.pearson, c.rmse);
      html << img_tag(png, cap);
    }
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
