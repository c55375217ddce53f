#include "metric/report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "metric/fit_figures.h"
#include "metric/motion_maps.h"
#include "metric/table_output.h"
#include "plm/version.h"
#include "plot/html.h"
#include "plot/provenance.h"
#include "stimuli/base64.h"

namespace plm {

namespace fs = std::filesystem;
using plot::html_escape;
using plot::significant;

namespace {

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path, std::ios::binary);
  o << text;
  if (!o) return InputError{path, "", "cannot write file"};
  return Ok{};
}

bool is_choice(const FitTable& t) { return t.model == FitModel::choice; }

// Table files and metric files of one method: the paper's under the historical
// names (table.*, metrics/<cell>.json), the choice model's beside them
// (choice-table.*, metrics/choice/<cell>.json). Each JSON carries the provenance.
Status write_method_files(const FitTable& t, const std::string& dir, const plot::Provenance* prov) {
  const std::string stem = is_choice(t) ? "choice-table" : "table";
  const std::string metrics = dir + (is_choice(t) ? "/metrics/choice" : "/metrics");
  std::error_code ec;
  fs::create_directories(metrics, ec);
  if (ec) return InputError{metrics, "", "cannot create directory: " + ec.message()};
  nlohmann::json j = table_json(t);
  if (prov) j["provenance"] = plot::to_json(*prov);
  for (auto [name, text] : std::vector<std::pair<std::string, std::string>>{
           {".md", table_markdown(t)}, {".csv", table_csv(t)}, {".txt", table_text(t)}, {".json", j.dump(2) + "\n"}}) {
    Status s = write_text(dir + "/" + stem + name, text);
    if (!s) return s;
  }
  for (size_t i = 0; i < t.cells.size(); ++i) {
    Metric m = t.metric(static_cast<int>(i));
    if (prov) {
      nlohmann::json fit = nlohmann::json::parse(m.fit);
      fit["provenance"] = plot::to_json(*prov);
      m.fit = fit.dump();
    }
    Status s = m.save(metrics + "/" + t.cells[i].name + ".json");
    if (!s) return s;
  }
  return Ok{};
}

// A table cell holding a number: shown rounded, sorted by its full value.
std::string td(double v, const std::string& shown, const std::string& cls = "num") {
  return "<td class=\"" + cls + "\" data-v=\"" + plot::fmt(v, "%.17g") + "\">" + shown + "</td>";
}
std::string td(double v, int digits = 3) { return td(v, significant(v, digits)); }
std::string fixed(double v, const char* f) { return plot::fmt(v, f); }

std::string flag(const std::string& cls, const std::string& mark, const std::string& title) {
  return "<span class=\"flag " + cls + "\" title=\"" + html_escape(title) + "\">" + mark + "</span>";
}

// The flags of a cell: † a parameter at its bound, ? weights not identified, ○ groups left out.
std::string flags(const FitTable& t, const FitCell& c) {
  std::string f;
  if (c.n_at_bound) f += flag("flag-bound", "&dagger;", "the exponent n is at its bound");
  if (c.scale_at_bound) f += flag("flag-bound", "&dagger;", "a scale s is at its bound");
  if (is_choice(t) && c.lapse_at_bound) f += flag("flag-bound", "&dagger;", "the lapse rate is at its bound");
  const auto unidentified = std::count(c.not_identified.begin(), c.not_identified.end(), true);
  if (unidentified) f += flag("flag-unidentified", "?", std::to_string(unidentified) + " weight(s) not identified");
  const auto out = std::count(c.excluded.begin(), c.excluded.end(), true);
  if (out) f += flag("flag-out", "&#9675;", std::to_string(out) + " group(s) left out");
  return f;
}

std::string parameter(const FitCell& c) {
  if (c.shaping == Shaping::power) return "n = " + significant(c.n, 3);
  if (!c.fit_scale) return "";
  std::string s = "s = ";
  for (size_t i = 0; i < c.scales.size(); ++i) s += (i ? " / " : "") + significant(c.scales[i], 3);
  return s;
}

std::string interval(const FitCell& c) {
  return significant(c.delta, 2) + " <span class=\"ci\">[" + significant(c.delta_interval[0], 2) + ", " +
         significant(c.delta_interval[1], 2) + "]</span>";
}

}  // namespace

std::string fit_table_html(const FitTable& t) {
  const bool ch = is_choice(t);
  std::ostringstream h;
  h << "<table class=\"fit sortable\" id=\"table-" << to_string(t.model) << "\"><thead><tr><th>cell</th>";
  if (ch)
    h << "<th>NLL</th><th>AIC</th><th>accuracy</th><th>CV NLL / trial</th><th>CV accuracy</th>"
         "<th>&Delta; CV NLL [95 %]</th><th>lapse</th><th>starts at best</th>";
  else
    h << "<th>difference</th><th>RMSE</th><th>CV RMSE</th><th>&Delta; CV RMSE [95 %]</th><th>c</th>";
  h << "<th>n / s</th><th>r</th><th>&rho;</th><th>flags</th></tr></thead><tbody>";
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const FitCell& c = t.cells[i];
    const bool best = static_cast<int>(i) == t.best, best_cv = static_cast<int>(i) == t.best_cv;
    h << "<tr" << (best ? " class=\"best\"" : "") << "><td class=\"name\">" << html_escape(c.name)
      << (best ? " <span class=\"star\" title=\"best cell\">&#9733;</span>" : "")
      << (best_cv ? " <span class=\"cvbest\" title=\"best held out\">CV</span>" : "") << "</td>";
    if (ch)
      h << td(c.nll, fixed(c.nll, "%.1f")) << td(c.aic, fixed(c.aic, "%.1f")) << td(c.accuracy)
        << td(c.cv_nll, t.cross_validated ? fixed(c.cv_nll, "%.4f") + " &plusmn; " + fixed(c.cv_nll_se, "%.4f") : "n/a")
        << td(c.cv_accuracy, t.cross_validated ? significant(c.cv_accuracy, 3) : "n/a") << td(c.delta, interval(c))
        << td(c.lapse, fixed(c.lapse, "%.3f")) << td(c.starts_at_best, fixed(100 * c.starts_at_best, "%.0f %%"));
    else
      h << td(c.difference) << td(c.rmse) << td(c.cv_rmse, t.cross_validated ? significant(c.cv_rmse, 3) : "n/a")
        << td(c.delta, interval(c)) << td(c.c);
    h << "<td>" << parameter(c) << "</td>" << td(c.pearson) << td(c.spearman) << "<td class=\"flags\">" << flags(t, c)
      << "</td></tr>";
  }
  h << "</tbody></table>\n<p class=\"legend\">&#9733; best cell by " << (ch ? "AIC" : "difference")
    << " (highlighted row); <b>CV</b> best held out (" << (ch ? "participant-held-out NLL" : "leave-one-walker-out RMSE")
    << "). Flags: " << flag("flag-bound", "&dagger;", "at bound") << " a parameter (n, s or lapse) at the edge of its search range; "
    << flag("flag-unidentified", "?", "not identified") << " weights not identified (bootstrap interval wider than "
    << plot::fmt(kNotIdentifiedFactor, "%.0f") << "&times; the weight); " << flag("flag-out", "&#9675;", "left out")
    << " groups left out (no difference between walkers). &Delta;: each cell against the held-out best, 95 % interval by "
       "resampling "
    << (ch ? "participants" : "walkers") << "; an interval containing 0 is no real difference. Click a column to sort.</p>\n";
  return h.str();
}

std::string fit_methods_text(const std::vector<const FitTable*>& tables) {
  std::ostringstream m;
  for (const FitTable* t : tables) {
    const bool ch = is_choice(*t);
    m << (m.tellp() > 0 ? " " : "");
    if (ch)
      m << "The choice method fitted each of the " << t->cells.size() << " metrics by maximum likelihood of every "
        << "trial's chosen pair (" << t->trials << " trials of " << t->participants << " participants, a softmax over the six "
        << "pairs of a trial with a lapse rate " << (t->choice_options.lapse < 0 ? "fitted" : "held at " + plot::fmt(t->choice_options.lapse, "%g"))
        << "), from " << t->choice_options.starts << " random starts per fit (seed " << t->choice_options.seed << ").";
    else
      m << "The difference method (the paper's) fitted each of the " << t->cells.size() << " metrics by least squares to "
        << "D over " << t->pairs.size() << " walker pairs (" << t->missing_pairs << " missing pairs left out), alternating "
        << "phase alignment and " << (t->options.method == FitMethod::exact ? "non-negative least squares" : "projected gradient descent")
        << " from " << t->options.starts << " random starts (seed " << t->options.seed << ").";
    m << " Each loop was resampled to " << t->samples << " samples per gait cycle.";
    if (t->cross_validated)
      m << " Cells were compared " << (ch ? "with participants held out" : "leaving one walker out") << ".";
    if (t->bootstrap > 0)
      m << " Weight intervals come from " << t->bootstrap << " bootstrap resamples of " << t->bootstrap_unit << ".";
    if (!t->cells.empty())
      m << " Best cell: " << t->cells[t->best].name << " (" << (ch ? "AIC" : "difference") << "), "
        << t->cells[t->best_cv].name << " held out";
    if (!t->cells.empty()) m << (ch ? "" : ", r = " + plot::fmt(t->cells[t->best].pearson, "%.2f")) << ".";
    if (t->noise_ceiling) m << " Noise ceiling (split-half, Spearman-Brown): " << plot::fmt(*t->noise_ceiling, "%.2f") << ".";
  }
  m << " Fitted with plm-fit " << kVersion << " (git " << kGitRevision << ").";
  return m.str();
}

namespace {

const char* kStyle =
    "body{font-family:sans-serif;margin:2em;max-width:80em;color:#222}h2{border-bottom:1px solid #ccc;padding-bottom:4px}"
    "table{border-collapse:collapse;font-size:13px;margin:6px 0}td,th{border:1px solid #ccc;padding:3px 7px}"
    "th{background:#f0f0f0;cursor:pointer;white-space:nowrap}td.num{text-align:right;font-variant-numeric:tabular-nums}"
    "td.name{white-space:nowrap}tr.best td{background:#fff3c4;font-weight:bold}.ci{color:#666;font-weight:normal}"
    ".flag{display:inline-block;min-width:1em;margin-right:2px;font-weight:bold;color:#a40}.star{color:#c80}"
    ".cvbest{font-size:10px;color:#fff;background:#2a6;border-radius:3px;padding:0 3px}.legend{font-size:12px;color:#444}"
    "figure{display:inline-block;margin:4px;vertical-align:top}figcaption{font-size:12px;max-width:30em}"
    ".kv td:first-child{font-weight:bold}code{font-size:12px}\n";

// Sorting without a server or a library: a click on a header sorts the body
// rows by that column (numbers by their data-v value, text otherwise).
const char* kSortScript =
    "<script>document.querySelectorAll('table.sortable').forEach(function(t){"
    "t.querySelectorAll('th').forEach(function(th,i){th.addEventListener('click',function(){"
    "var b=t.tBodies[0],r=Array.from(b.rows),up=th.dataset.dir!=='asc';th.dataset.dir=up?'asc':'desc';"
    "function k(x){var c=x.cells[i],v=c.getAttribute('data-v');return v===null?c.textContent:parseFloat(v);}"
    "r.sort(function(a,c){var p=k(a),q=k(c);var o=(typeof p==='number'&&typeof q==='number')?p-q:String(p).localeCompare(String(q));"
    "return up?o:-o;});r.forEach(function(x){b.appendChild(x);});});});});</script>\n";

std::string img_tag(const std::string& png, double width, const std::string& caption, const std::string& files) {
  return "<figure><img width=\"" + std::to_string(static_cast<int>(width)) + "\" src=\"data:image/png;base64," +
         base64_encode(png) + "\" alt=\"" + html_escape(caption) + "\"><figcaption>" + html_escape(caption) +
         " <span class=\"ci\">(" + html_escape(files) + ".svg, .pdf, .png)</span></figcaption></figure>";
}

// Writes a chart under figures/ and returns its <figure>.
Result<std::string> figure(const plot::Chart& c, const std::string& dir, const std::string& stem, const std::string& caption) {
  auto f = plot::write_figure(c, dir + "/figures/" + stem);
  if (!f) return f.error();
  return img_tag(f->png, f->width, caption, "figures/" + stem);
}

// Motion maps of the perceived most and least different pairs, one colour scale per map kind.
Result<std::string> motion_map_section(const FitTable& t, const std::vector<WalkerFeatures>& features, const std::string& dir) {
  if (features.empty() || t.pairs.empty()) return std::string();
  const auto hi = std::max_element(t.target.begin(), t.target.end()) - t.target.begin();
  const auto lo = std::min_element(t.target.begin(), t.target.end()) - t.target.begin();
  MapScales shared;
  for (auto p : {hi, lo})
    for (const auto& [k, v] : map_maxima(features[t.pairs[p].first], features[t.pairs[p].second], t.groups, true))
      shared[k] = std::max(shared[k], v);
  std::string h = "<h2>Motion maps</h2><p>The perceived most different and most similar pairs. Each map kind (a component, or "
                  "a group of a component) has one colour scale across both pairs, so the maps compare; red: the best phase.</p>";
  for (auto p : {hi, lo}) {
    const auto [a, b] = t.pairs[p];
    const std::string an = t.walkers.empty() ? std::to_string(a) : t.walkers[a];
    const std::string bn = t.walkers.empty() ? std::to_string(b) : t.walkers[b];
    const std::string sub = dir + "/figures/maps/" + an + "-" + bn;
    std::error_code ec;
    fs::create_directories(sub, ec);
    auto files = write_motion_maps(features[a], features[b], t.groups, sub, an, bn, shared);
    if (!files) return files.error();
    h += "<h3>" + html_escape(an) + " vs " + html_escape(bn) + " (perceived D = " + significant(t.target[p], 3) + ")</h3>";
    for (const MapFile& f : *files) {
      if (!f.group.empty()) continue;  // the report shows the components; the group maps are files
      h += img_tag(f.png, 470, std::string(to_string(f.component)) + " of " + an + " against " + bn,
                   "figures/maps/" + an + "-" + bn + "/" + to_string(f.component));
    }
  }
  return h + "<p class=\"legend\">Per-group maps (e.g. positions-thigh) sit beside these files.</p>";
}

std::string summary_paragraph(const FitTable* diff, const FitTable* choice) {
  const FitTable& t = diff ? *diff : *choice;
  std::ostringstream h;
  h << "<p>" << t.walkers.size() << " walkers, " << t.pairs.size() << " pairs (" << t.missing_pairs
    << " missing), N = " << t.samples << " samples per cycle.";
  if (diff)
    h << " <b>Difference method</b> (the paper's: least squares on D = 1 &minus; chosen/shown): best by difference <b>"
      << html_escape(diff->cells[diff->best].name) << "</b>, by cross-validated RMSE <b>"
      << html_escape(diff->cells[diff->best_cv].name) << "</b>.";
  if (choice) {
    h << " <b>Choice method</b> (maximum likelihood of each trial's chosen pair): " << choice->trials << " trials of "
      << choice->participants << " participants; best by AIC <b>" << html_escape(choice->cells[choice->best].name)
      << "</b>, by participant-held-out NLL <b>" << html_escape(choice->cells[choice->best_cv].name)
      << "</b>. Chance: NLL " << plot::fmt(choice->chance_nll, "%.4f") << " per trial, accuracy "
      << plot::fmt(1.0 / 6.0, "%.3f");
    if (choice->agreement_ceiling)
      h << "; the participants' own agreement (the others' favourite pair chosen) " << plot::fmt(*choice->agreement_ceiling, "%.3f");
    h << ".";
  }
  if (t.noise_ceiling) h << " Noise ceiling of D (split-half, Spearman&ndash;Brown): " << plot::fmt(*t.noise_ceiling, "%.3f") << ".";
  h << "</p>";
  return h.str();
}

// Scatter and weight figures of every cell of one method.
Result<std::string> method_figures(const FitTable& m, const std::string& dir) {
  const std::string tag = is_choice(m) ? "choice-" : "";
  std::string h = "<h3>Predicted against perceived D</h3>";
  for (const FitCell& c : m.cells) {
    auto f = figure(scatter_chart(m, c), dir, "scatter-" + tag + c.name,
                    c.name + ": model prediction against perceived D per walker pair; dashed: identity; r = " +
                        plot::fmt(c.pearson, "%.3f"));
    if (!f) return f.error();
    h += *f;
  }
  h += "<h3>Weights per group with bootstrap 95 % intervals</h3>";
  for (const FitCell& c : m.cells) {
    auto f = figure(weights_chart(m, c), dir, "weights-" + tag + c.name,
                    c.name + ": fitted weight per group" + (c.w_interval.empty() ? "" : " with its bootstrap 95 % interval"));
    if (!f) return f.error();
    h += *f;
  }
  return h;
}

}  // namespace

Status write_fit_outputs(const std::vector<const FitTable*>& tables, const std::vector<WalkerFeatures>& features,
                         const std::string& dir, const plot::Provenance* prov) {
  std::error_code ec;
  for (const std::string& d : {dir, dir + "/metrics", dir + "/figures", dir + "/figures/maps"}) {
    fs::create_directories(d, ec);
    if (ec) return InputError{d, "", "cannot create directory: " + ec.message()};
  }
  const FitTable* diff = nullptr;
  const FitTable* choice = nullptr;
  for (const FitTable* t : tables) (is_choice(*t) ? choice : diff) = t;
  if (!diff && !choice) return InputError{dir, "", "nothing to write"};
  for (const FitTable* t : tables)
    if (Status s = write_method_files(*t, dir, prov); !s) return s;
  std::ostringstream html;
  html << "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>plm-fit report</title><style>" << kStyle
       << "</style></head><body><h1>plm-fit: perceptual metric fit</h1>" << summary_paragraph(diff, choice);
  html << "<h2>Methods</h2><p id=\"methods\">" << html_escape(fit_methods_text(tables))
       << "</p><p class=\"legend\">Generated from the data; edit freely.</p>";
  for (const FitTable* m : {diff, choice}) {
    if (!m) continue;
    html << "<h2>" << (m == choice ? "Choice method" : "Difference method") << "</h2>" << fit_table_html(*m);
    auto figs = method_figures(*m, dir);
    if (!figs) return figs.error();
    html << *figs;
  }
  if (choice && !choice->cells.empty()) {
    const FitCell& b = choice->cells[choice->best];
    auto f = figure(calibration_chart(b), dir, "calibration-" + b.name,
                    b.name + ": predicted choice probability (ten bins) against the observed choice rate");
    if (!f) return f.error();
    html << "<h2>Calibration of the choice model</h2>" << *f;
  }
  auto maps = motion_map_section(diff ? *diff : *choice, features, dir);
  if (!maps) return maps.error();
  html << *maps;
  if (prov) html << plot::provenance_html(*prov);
  html << kSortScript << "</body></html>\n";
  return write_text(dir + "/report.html", html.str());
}

}  // namespace plm
