#include "analysis/report_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "analysis/balance.h"
#include "analysis/demographics_summary.h"
#include "analysis/figures.h"
#include "plm/version.h"
#include "plot/html.h"
#include "stimuli/base64.h"

namespace plm::analysis {
namespace {

using nlohmann::json;
using plot::fmt;

std::string esc(const std::string& s) { return plot::html_escape(s); }

// NaN (missing, undefined) becomes JSON null, never a number.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<std::string> walker_ids(const Study& st) {
  std::vector<std::string> ids;
  for (const auto& w : st.walkers) ids.push_back(w.id);
  return ids;
}

json matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(num(m(r, c)));
    rows.push_back(row);
  }
  return rows;
}

json matrix(const Eigen::MatrixXi& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// The observed triangle fraction beside its null (the same trials answered at random).
json triangle_json(const StudyAnalysis& a) {
  const TriangleNull& t = a.triangle_null;
  return {{"satisfied", a.triangle.satisfied}, {"total", a.triangle.total}, {"fraction", num(a.triangle.fraction)},
          {"null_fraction", num(t.fraction)}, {"null_interval", json::array({num(t.lo), num(t.hi)})},
          {"null_permutations", t.permutations}, {"null_p", num(t.p)}};
}

std::vector<std::string> cluster_names(const StudyAnalysis& a) {
  if (a.agreement.available) return a.agreement.cluster_label;
  return {"cluster 1", "cluster 2"};
}

// The observed fraction, then what random answers on the same trials give, then
// what that means: on saturated data the fraction alone cannot fail.
std::string triangle_sentence(const StudyAnalysis& a) {
  const TriangleNull& t = a.triangle_null;
  const auto pct = [](double v) { return fmt(100 * v, "%.1f"); };
  std::string s = pct(a.triangle.fraction) + " % of triangle inequalities hold (" + std::to_string(a.triangle.satisfied) +
                  " of " + std::to_string(a.triangle.total) + "; the paper: 98.6 %)";
  if (t.permutations == 0 || t.fractions.empty()) return s;
  s += "; under random answers on the same trials " + pct(t.fraction) + " %";
  const std::string runs = std::to_string(t.permutations) + " permutations";
  // Saturated data often give the same fraction in every permutation: say so, not "[100.0, 100.0]".
  const auto [lo, hi] = std::minmax_element(t.fractions.begin(), t.fractions.end());
  s += *lo == *hi ? " in all " + runs + " (p = " + fmt(t.p) + "): "
                  : " [" + pct(t.lo) + ", " + pct(t.hi) + "] (p = " + fmt(t.p) + ", " + runs + "): ";
  if (t.p < 0.05) return s + "above what random answers give";
  if (a.triangle.fraction < t.lo)
    return s + "below random answers: consistent answers spread D towards 0 and 1, and that alone breaks some "
               "triangles, so the figure is no test of a metric";
  return s + "random answers do as well, so the figure says little about these data";
}

Status write_file(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) return InputError{p.string(), "", "cannot write file"};
  return Ok{};
}

}  // namespace

plot::Provenance study_provenance(const Study& st, const AnalysisOptions& o, int argc, const char* const* argv) {
  plot::Provenance p = plot::make_provenance("plm-analyze", argc, argv);
  for (const auto& f : st.files) plot::add_input(p, f);
  p.seeds = {{"seed", o.seed}, {"kmeans", o.seed}, {"split_half", o.seed + 1}, {"bootstrap", o.seed + 2},
             {"triangle_null", o.seed + 3}};
  return p;
}

json matrix_json(const AnalysedStudy& s) {
  const Study& st = s.study;
  const StudyAnalysis& a = s.analysis;
  const std::vector<std::string> ids = walker_ids(st);
  json j;
  j["walkers"] = ids;
  json labels = json::object();
  for (const auto& w : st.walkers) labels[w.id] = w.label;
  j["labels"] = labels;
  j["difference"] = matrix(a.difference);
  j["shown"] = matrix(a.counts.shown);
  j["chosen"] = matrix(a.counts.chosen);
  j["triangle_inequality"] = triangle_json(a);
  json order = json::array(), scores = json::array(), ev = json::array();
  for (int i : a.pca.order) order.push_back(ids[i]);
  const int nc = std::min<int>(3, static_cast<int>(a.pca.scores.cols()));
  for (int i = 0; i < a.pca.scores.rows(); ++i) {
    json row = json::array();
    for (int c = 0; c < nc; ++c) row.push_back(a.pca.scores(i, c));
    scores.push_back(row);
  }
  for (int c = 0; c < a.pca.explained_variance.size(); ++c) ev.push_back(a.pca.explained_variance(c));
  j["pca"] = {{"order", order}, {"scores", scores}, {"explained_variance", ev}};
  json memb = json::array();
  for (int i = 0; i < a.kmeans.membership.rows(); ++i)
    memb.push_back(json::array({a.kmeans.membership(i, 0), a.kmeans.membership(i, 1)}));
  j["kmeans"] = {{"labels", a.kmeans.labels}, {"membership", memb}, {"seed", a.kmeans.seed}};
  json sessions = json::array();
  for (int si : s.selection.sessions) sessions.push_back(st.sessions[si].info.uuid);
  j["sessions"] = sessions;
  j["stimulus_set_hash"] = st.stimulus_set_hash;
  j["stimulus_set_name"] = st.stimulus_set_name;
  j["reliability"] = {{"split_half", num(a.split_half.available ? a.split_half.r : NAN)},
                      {"spearman_brown", num(a.split_half.available ? a.split_half.spearman_brown : NAN)}};
  j["software_version"] = plm::kVersion;
  if (s.provenance) j["provenance"] = plot::to_json(*s.provenance);
  return j;
}

json summary_json(const AnalysedStudy& s) {
  const Study& st = s.study;
  const Selection& sel = s.selection;
  const StudyAnalysis& a = s.analysis;
  const std::vector<std::string> ids = walker_ids(st);
  json j;
  j["software_version"] = plm::kVersion;
  if (s.provenance) j["provenance"] = plot::to_json(*s.provenance);
  j["methods"] = methods_text(s);
  j["inputs"] = st.files;
  j["warnings"] = st.warnings;
  j["stimulus_set"] = {{"name", st.stimulus_set_name}, {"hash", st.stimulus_set_hash}};
  j["walkers"] = ids;
  j["options"] = {{"include_incomplete", s.inclusion.include_incomplete},
                  {"include_simulated", s.inclusion.include_simulated},
                  {"include_mixed", s.inclusion.include_mixed},
                  {"exclude", s.inclusion.exclude},
                  {"max_median_rt_s", s.inclusion.max_median_rt_s ? json(*s.inclusion.max_median_rt_s) : json(nullptr)},
                  {"max_timeout_share", s.inclusion.max_timeout_share ? json(*s.inclusion.max_timeout_share) : json(nullptr)},
                  {"seed", s.options.seed},
                  {"kmeans_restarts", s.options.kmeans_restarts},
                  {"split_half_repeats", s.options.split_half_repeats},
                  {"bootstrap_repeats", s.options.bootstrap_repeats},
                  {"triangle_null_permutations", s.options.triangle_null_permutations}};
  json sessions = json::array();
  for (int si : sel.sessions) {
    const auto& e = st.sessions[si];
    sessions.push_back({{"uuid", e.info.uuid}, {"participant", e.info.participant}, {"file", e.file},
                        {"status", schema::to_string(e.info.status)}, {"started_at", e.info.started_at},
                        {"mode", e.info.mode}});
    // Counterbalancing (schema version 3): null when the session was not counterbalanced.
    sessions.back()["participant_index"] = e.info.participant_index ? json(*e.info.participant_index) : json(nullptr);
    sessions.back()["counterbalancing"] = e.info.counterbalancing.empty() ? json(nullptr) : json(e.info.counterbalancing);
  }
  j["sessions"] = sessions;
  json ex = json::array();
  for (const auto& e : sel.exclusions)
    ex.push_back({{"session", e.session_uuid}, {"participant", e.participant}, {"file", e.file}, {"reason", e.reason}});
  j["exclusions"] = ex;
  j["counts"] = {{"sessions", sel.sessions.size()}, {"participants", sel.participants.size()},
                 {"trials", sel.choices.size()}};
  j["coverage"] = {{"pairs", a.coverage.pairs}, {"missing", a.coverage.missing}, {"min_shown", a.coverage.min_shown},
                   {"median_shown", a.coverage.median_shown}, {"max_shown", a.coverage.max_shown}};
  json fails = json::array();
  for (const auto& f : a.triangle.failures)
    fails.push_back({{"a", ids[f.a]}, {"b", ids[f.b]}, {"via", ids[f.c]}, {"violation", f.violation},
                     {"d_ab", a.difference(f.a, f.b)}, {"d_a_via", a.difference(f.a, f.c)},
                     {"d_via_b", a.difference(f.c, f.b)}});
  j["triangle_inequality"] = triangle_json(a);
  j["triangle_inequality"]["null_seed"] = a.triangle_null.seed;
  j["triangle_inequality"]["failures"] = fails;
  const json m = matrix_json(s);
  j["pca"] = m["pca"];
  j["pca"]["first_component_loadings"] =
      a.pca.loadings.cols() ? json(std::vector<double>(a.pca.loadings.col(0).data(),
                                                       a.pca.loadings.col(0).data() + a.pca.loadings.rows()))
                            : json::array();
  json km = m["kmeans"];
  km["restarts"] = a.kmeans.restarts;
  km["inertia"] = a.kmeans.inertia;
  km["clusters_numbered"] = "along the first principal component: cluster 0 at the low end";
  km["dividing_line"] = a.crossing.found
                            ? json{{"pc1_position", a.crossing.position},
                                   {"between", {ids[a.pca.order[a.crossing.after_rank]], ids[a.pca.order[a.crossing.after_rank + 1]]}},
                                   {"after_rank", a.crossing.after_rank},
                                   {"crossings", a.crossing.crossings}}
                            : json(nullptr);
  if (a.agreement.available) {
    json mis = json::array();
    for (int i : a.agreement.misplaced) mis.push_back(ids[i]);
    km["label_agreement"] = {{"cluster_label", a.agreement.cluster_label}, {"labelled", a.agreement.labelled},
                             {"agreeing", a.agreement.agreeing}, {"fraction", a.agreement.fraction},
                             {"misplaced", mis}};
  } else {
    km["label_agreement"] = nullptr;
  }
  j["kmeans"] = km;
  j["reliability"] = {{"available", a.split_half.available}, {"repeats", a.split_half.repeats},
                      {"split_half", num(a.split_half.r)}, {"split_half_p025", num(a.split_half.r_p025)},
                      {"split_half_p975", num(a.split_half.r_p975)},
                      {"spearman_brown", num(a.split_half.spearman_brown)}, {"seed", s.options.seed + 1},
                      {"note", "mean Pearson r over random participant halves; Spearman-Brown 2r/(1+r) is the noise ceiling for a fitted metric"}};
  j["bootstrap"] = {{"repeats", a.bootstrap.repeats}, {"seed", s.options.seed + 2}, {"percentiles", {2.5, 97.5}},
                    {"lo", matrix(a.bootstrap.lo)}, {"hi", matrix(a.bootstrap.hi)}};
  json coords = json::array();
  for (int i = 0; i < a.mds.coords.rows(); ++i) coords.push_back({a.mds.coords(i, 0), a.mds.coords(i, 1)});
  j["mds"] = {{"coords", coords},
              {"eigenvalues", std::vector<double>(a.mds.eigenvalues.data(), a.mds.eigenvalues.data() + a.mds.eigenvalues.size())},
              {"negative_share", a.mds.negative_share},
              {"explained_2d", a.mds.explained_2d},
              {"imputation", "missing entries replaced by the mean of the present off-diagonal entries"}};
  j["balance"] = to_json(study_balance(st, sel), ids);
  const Demographics demo = study_demographics(st);
  j["demographics"] = {{"fields", demo.fields}, {"summary", demographics_summary(demo, sel.participants)}};
  json table = json::array();
  for (const auto& p : sel.stats) {
    json row = {{"participant", p.participant}, {"sessions", p.sessions}, {"trials_answered", p.answered},
                {"timeouts", p.timeouts}, {"aborted", p.aborted}, {"median_rt_s", num(p.median_rt_s)},
                {"timeout_share", p.timeout_share}, {"dropped_frames", p.dropped_frames},
                {"excluded", p.excluded.empty() ? json(nullptr) : json(p.excluded)}};
    auto answers = demo.answers.find(p.participant);
    row["demographics"] = answers == demo.answers.end() ? json(nullptr) : json::parse(answers->second.dump());
    row["agreement_top_pair"] = nullptr;
    row["agreement_correlation"] = nullptr;
    for (size_t k = 0; k < sel.participants.size(); ++k)
      if (sel.participants[k] == p.participant && k < a.participants.size()) {
        row["agreement_top_pair"] = num(a.participants[k].top_pair);
        row["agreement_correlation"] = num(a.participants[k].correlation);
      }
    table.push_back(row);
  }
  j["participants"] = table;
  j["imputation"] = "PCA and k-means treat each row of D as a point; a missing entry is replaced by its column's mean";
  return j;
}

std::string matrix_csv(const std::vector<std::string>& ids, const Eigen::MatrixXd& m) {
  std::string s = "walker";
  for (const auto& id : ids) s += "," + id;
  s += "\n";
  char b[64];
  for (int r = 0; r < m.rows(); ++r) {
    s += ids[r];
    for (int c = 0; c < m.cols(); ++c) {
      s += ",";
      if (std::isfinite(m(r, c))) {
        std::snprintf(b, sizeof b, "%.10g", m(r, c));
        s += b;
      }
    }
    s += "\n";
  }
  return s;
}

std::string report_html(const AnalysedStudy& s, const std::vector<ReportFigure>& figures) {
  const Study& st = s.study;
  const Selection& sel = s.selection;
  const StudyAnalysis& a = s.analysis;
  const std::vector<std::string> ids = walker_ids(st);
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>plm-analyze report</title>\n<style>\n"
       "body{font-family:sans-serif;margin:24px;max-width:1180px;color:#222}h1{font-size:22px}h2{font-size:18px;"
       "border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:28px}table{border-collapse:collapse;font-size:13px}"
       "td,th{border:1px solid #ccc;padding:3px 7px;text-align:left}th{background:#f0f0f0}.num{text-align:right}"
       ".warn{color:#a40}.grid{display:flex;flex-wrap:wrap;gap:16px}.grid figure{margin:0}img{max-width:100%;"
       "border:1px solid #ddd}.kv td:first-child{font-weight:bold}figcaption{font-size:13px;color:#555}\n"
       "</style></head><body>\n";
  h += "<h1>plm-analyze report</h1>\n<table class=\"kv\">";
  auto kv = [&](const std::string& k, const std::string& v) { h += "<tr><td>" + esc(k) + "</td><td>" + v + "</td></tr>"; };
  kv("stimulus set", esc(st.stimulus_set_name) + " <code>" + esc(st.stimulus_set_hash.substr(0, 16)) + "</code>");
  kv("sessions counted", std::to_string(sel.sessions.size()) + " of " + std::to_string(st.sessions.size()));
  kv("participants", std::to_string(sel.participants.size()));
  kv("answered trials counted", std::to_string(sel.choices.size()));
  kv("walkers", std::to_string(ids.size()));
  kv("software", esc(std::string("plm-analyze ") + plm::kVersion + " (git " + plm::kGitRevision + ")"));
  h += "</table>\n";
  h += "<h2>Methods</h2>\n<p id=\"methods\">" + esc(methods_text(s)) +
       "</p><p style=\"font-size:12px;color:#555\">Generated from the data; edit freely. The same text is in "
       "summary.json under \"methods\".</p>\n";
  for (const auto& w : st.warnings) h += "<p class=\"warn\">warning: " + esc(w) + "</p>\n";

  h += "<h2>Inputs and exclusions</h2>\n<p>" + std::to_string(st.files.size()) + " database file(s) read";
  // A short list helps; ten thousand file names do not.
  if (st.files.size() <= 40) {
    h += ":</p><p style=\"font-size:12px;color:#555\">";
    for (size_t i = 0; i < st.files.size(); ++i) h += (i ? ", " : "") + esc(st.files[i]);
  }
  h += "</p>\n";
  if (sel.exclusions.empty()) {
    h += "<p>No session excluded.</p>\n";
  } else {
    h += "<table><tr><th>file</th><th>participant</th><th>session</th><th>reason</th></tr>";
    for (const auto& e : sel.exclusions)
      h += "<tr><td>" + esc(e.file) + "</td><td>" + esc(e.participant) + "</td><td><code>" + esc(e.session_uuid.substr(0, 8)) +
           "</code></td><td>" + esc(e.reason) + "</td></tr>";
    h += "</table>\n";
  }

  h += "<h2>Coverage and consistency</h2>\n<table class=\"kv\">";
  kv("pairs", std::to_string(a.coverage.pairs) + " (" + std::to_string(a.coverage.missing) + " never shown: missing)");
  kv("times shown per pair", "min " + std::to_string(a.coverage.min_shown) + ", median " + fmt(a.coverage.median_shown, "%.1f") +
                                 ", max " + std::to_string(a.coverage.max_shown));
  kv("triangle inequality", triangle_sentence(a));
  kv("split-half reliability", a.split_half.available
                                   ? "r = " + fmt(a.split_half.r) + " (95 % of splits " + fmt(a.split_half.r_p025) + " to " +
                                         fmt(a.split_half.r_p975) + "), Spearman&ndash;Brown " + fmt(a.split_half.spearman_brown) +
                                         " over " + std::to_string(a.split_half.repeats) + " random halves: the noise ceiling for a fit"
                                   : "n/a (needs two participants)");
  kv("MDS", "negative eigenvalue share " + fmt(a.mds.negative_share) + " (0 = Euclidean); 2-D keeps " +
                fmt(100 * a.mds.explained_2d, "%.1f") + " % of the positive mass");
  kv("PCA", "first component explains " + fmt(100 * (a.pca.explained_variance.size() ? a.pca.explained_variance(0) : 0), "%.1f") + " %");
  std::string km = "inertia " + fmt(a.kmeans.inertia) + ", " + std::to_string(a.kmeans.restarts) + " restarts, seed " +
                   std::to_string(a.kmeans.seed);
  if (a.crossing.found)
    km += "; dividing line between " + esc(ids[a.pca.order[a.crossing.after_rank]]) + " and " +
          esc(ids[a.pca.order[a.crossing.after_rank + 1]]) + " (PC1 = " + fmt(a.crossing.position) + ")";
  kv("k-means (k = 2)", km);
  if (a.agreement.available) {
    std::string mis;
    for (int i : a.agreement.misplaced) mis += (mis.empty() ? "" : ", ") + esc(ids[i]);
    kv("clusters vs labels", std::to_string(a.agreement.agreeing) + " of " + std::to_string(a.agreement.labelled) + " (" +
                                 fmt(100 * a.agreement.fraction, "%.0f") + " %) agree; placed against their label: " +
                                 (mis.empty() ? "none" : mis));
  }
  h += "</table>\n";
  if (!a.triangle.failures.empty()) {
    h += "<p>Worst triangle failures (D(a,b) &gt; D(a,c) + D(c,b)):</p><table><tr><th>a</th><th>b</th><th>via c</th><th>violation</th></tr>";
    for (size_t i = 0; i < std::min<size_t>(10, a.triangle.failures.size()); ++i) {
      const auto& f = a.triangle.failures[i];
      h += "<tr><td>" + esc(ids[f.a]) + "</td><td>" + esc(ids[f.b]) + "</td><td>" + esc(ids[f.c]) + "</td><td class=\"num\">" +
           fmt(f.violation) + "</td></tr>";
    }
    h += "</table>\n";
  }

  h += "<h2>Figures</h2>\n<div class=\"grid\">";
  for (size_t i = 0; i < figures.size(); ++i) {
    const ReportFigure& f = figures[i];
    h += "<figure id=\"fig-" + esc(f.stem) + "\"><img width=\"" + std::to_string(static_cast<int>(f.width)) + "\" alt=\"" + esc(f.caption) + "\" src=\"data:image/png;base64," +
         base64_encode(f.png) + "\"><figcaption><b>Figure " + std::to_string(i + 1) + ".</b> " + esc(f.caption) +
         " <span class=\"files\">(" + esc(f.stem) + ".svg, " + esc(f.stem) + ".pdf, " + esc(f.stem) +
         ".png)</span></figcaption></figure>\n";
  }
  h += "</div>\n";

  const StudyBalance bal = study_balance(st, sel);
  h += "<h2 id=\"balance\">Counterbalancing</h2>\n<p>" + esc(balance_sentence(bal)) + ".</p>\n";
  h += "<table><tr><th>walker</th><th>top left</th><th>top right</th><th>bottom left</th><th>bottom right</th>"
       "<th>shown</th></tr>";
  for (size_t w = 0; w < ids.size() && w < bal.position_counts.size(); ++w) {
    h += "<tr><td>" + esc(ids[w]) + "</td>";
    for (int c : bal.position_counts[w]) h += "<td class=\"num\">" + std::to_string(c) + "</td>";
    h += "<td class=\"num\">" + std::to_string(bal.appearances[w]) + "</td></tr>";
  }
  h += "</table>\n";

  const Demographics demo = study_demographics(st);
  if (!demo.fields.empty()) {
    h += "<h2 id=\"demographics\">Demographics</h2>\n<p>Over the " + std::to_string(sel.participants.size()) +
         " counted participants (each participant's first session with answers):</p><ul>";
    for (const auto& l : demographics_lines(demographics_summary(demo, sel.participants), demo.fields))
      h += "<li>" + esc(l) + "</li>";
    h += "</ul>\n";
  }

  h += "<h2>Participants</h2>\n<table><tr><th>participant</th><th>sessions</th><th>answered</th><th>timeouts</th>"
       "<th>median RT (s)</th><th>dropped frames</th><th>chose the rest's closest pair</th><th>r with the rest</th><th>excluded</th>";
  for (const auto& f : demo.fields) h += "<th>" + esc(f) + "</th>";
  h += "</tr>";
  for (const auto& p : sel.stats) {
    std::string top = "", cor = "";
    for (size_t k = 0; k < sel.participants.size(); ++k)
      if (sel.participants[k] == p.participant && k < a.participants.size()) {
        top = fmt(100 * a.participants[k].top_pair, "%.0f") + " %";
        cor = fmt(a.participants[k].correlation, "%.2f");
      }
    h += "<tr><td>" + esc(p.participant) + "</td><td class=\"num\">" + std::to_string(p.sessions.size()) + "</td><td class=\"num\">" +
         std::to_string(p.answered) + "</td><td class=\"num\">" + std::to_string(p.timeouts) + "</td><td class=\"num\">" +
         fmt(p.median_rt_s, "%.2f") + "</td><td class=\"num\">" + std::to_string(p.dropped_frames) + "</td><td class=\"num\">" + top +
         "</td><td class=\"num\">" + cor + "</td><td>" + esc(p.excluded) + "</td>";
    for (const auto& f : demo.fields) h += "<td>" + esc(demographic_cell(demo, p.participant, f)) + "</td>";
    h += "</tr>";
  }
  h += "</table>\n<p>Chance for &ldquo;chose the rest's closest pair&rdquo; is 1 in 6 (17 %).</p>\n";
  if (s.provenance) h += plot::provenance_html(*s.provenance);
  h += "<p style=\"color:#777;font-size:12px\">Written by plm-analyze " + esc(plm::kVersion) +
       ". matrix.json, summary.json, the CSV files and the figures as SVG, PDF and PNG sit beside this report.</p>\n"
       "</body></html>\n";
  return h;
}

namespace {

// The study's design, from the first counted session's configuration.
struct Design {
  int trials = 0;
  double time_limit_s = 0;
  std::string design;
};

Design study_design(const AnalysedStudy& s) {
  Design d;
  if (s.selection.sessions.empty()) return d;
  const json c = json::parse(s.study.sessions[s.selection.sessions[0]].info.config_json, nullptr, false);
  if (!c.is_object()) return d;
  d.trials = c.value("trials", 0);
  d.time_limit_s = c.value("time_limit_s", 0.0);
  d.design = c.value("design", std::string());
  return d;
}

std::string plural(size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::string methods_text(const AnalysedStudy& s) {
  const Study& st = s.study;
  const Selection& sel = s.selection;
  const StudyAnalysis& a = s.analysis;
  const Design d = study_design(s);
  std::string m = plural(sel.participants.size(), "participant", "participants") + " took part in " +
                  plural(sel.sessions.size(), "counted session", "counted sessions") + " (" +
                  plural(sel.exclusions.size(), "session", "sessions") + " excluded";
  if (!sel.exclusions.empty()) {
    std::string reasons;
    for (size_t i = 0; i < sel.exclusions.size() && i < 3; ++i) reasons += (i ? "; " : "") + sel.exclusions[i].reason;
    m += ": " + reasons + (sel.exclusions.size() > 3 ? "; ..." : "");
  }
  m += "). On each trial four of the " + std::to_string(st.walkers.size()) + " walkers of the stimulus set '" +
       st.stimulus_set_name + "' walked in place in a 2x2 grid and the participant chose the two that walked most alike";
  if (d.time_limit_s > 0) m += " within " + fmt(d.time_limit_s, "%g") + " s";
  m += ".";
  if (d.trials > 0) m += " Each session had " + std::to_string(d.trials) + " trials" + (d.design.empty() ? "" : " (" + d.design + " design)") + ".";
  m += " " + std::to_string(sel.choices.size()) + " answered trials were counted; timeouts and practice trials were not. "
       "The perceptual difference of two walkers is D = 1 - chosen/shown over the trials that showed them together (pairs "
       "shown " + std::to_string(a.coverage.min_shown) + " to " + std::to_string(a.coverage.max_shown) + " times, median " +
       fmt(a.coverage.median_shown, "%.1f") + "; " + std::to_string(a.coverage.missing) + " never shown). ";
  m += fmt(100 * a.triangle.fraction, "%.1f") + " % of the triangle inequalities of D hold";
  if (a.triangle_null.permutations > 0)
    m += "; answering the same trials at random gives " + fmt(100 * a.triangle_null.fraction, "%.1f") + " % (95 % of " +
         std::to_string(a.triangle_null.permutations) + " permutations " + fmt(100 * a.triangle_null.lo, "%.1f") + " to " +
         fmt(100 * a.triangle_null.hi, "%.1f") + " %, p = " + fmt(a.triangle_null.p) + ")";
  m += ".";
  if (a.split_half.available)
    m += " Split-half reliability over " + std::to_string(a.split_half.repeats) + " random halves of the participants was r = " +
         fmt(a.split_half.r, "%.2f") + " (Spearman-Brown " + fmt(a.split_half.spearman_brown, "%.2f") + ").";
  m += " The rows of D (missing entries replaced by their column mean) were analysed by principal component analysis "
       "(first component " + fmt(100 * (a.pca.explained_variance.size() ? a.pca.explained_variance(0) : 0), "%.1f") +
       " % of the variance) and k-means with k = 2 (k-means++ seeding, best of " + std::to_string(a.kmeans.restarts) +
       " restarts, seed " + std::to_string(a.kmeans.seed) + "), with fuzzy memberships (m = 2) along the first component";
  if (a.agreement.available)
    m += "; " + std::to_string(a.agreement.agreeing) + " of " + std::to_string(a.agreement.labelled) +
         " walkers fell in the cluster of their label";
  m += ". Bootstrap intervals resample participants " + std::to_string(a.bootstrap.repeats) +
       " times. Analysed with plm-analyze " + std::string(plm::kVersion) + " (git " + plm::kGitRevision + ").";
  return m;
}

Status write_outputs(const std::string& out_dir, const AnalysedStudy& s) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) return InputError{out_dir, "", "cannot create the output folder"};
  const fs::path dir(out_dir);
  const std::vector<std::string> ids = walker_ids(s.study);
  const StudyAnalysis& a = s.analysis;
  if (auto r = write_file(dir / "matrix.json", matrix_json(s).dump(1) + "\n"); !r) return r;
  if (auto r = write_file(dir / "difference.csv", matrix_csv(ids, a.difference)); !r) return r;
  if (auto r = write_file(dir / "shown.csv", matrix_csv(ids, a.counts.shown.cast<double>())); !r) return r;
  if (auto r = write_file(dir / "chosen.csv", matrix_csv(ids, a.counts.chosen.cast<double>())); !r) return r;
  if (auto r = write_file(dir / "summary.json", summary_json(s).dump(1) + "\n"); !r) return r;
  std::vector<std::string> labels;
  for (const auto& w : s.study.walkers) labels.push_back(w.label);
  const int after = a.crossing.found ? a.crossing.after_rank : -1;
  const std::vector<std::tuple<std::string, plot::Chart, std::string>> charts = {
      {"heatmap", heatmap_figure(a.difference, ids, a.pca.order, after),
       "The perceptual difference matrix D in first-component order (dark = similar, light = different; a grey cross: "
       "never shown together). Dashed green: the k-means cluster threshold."},
      {"membership", membership_figure(a.kmeans.membership, ids, a.pca.order, after, cluster_names(a)),
       "Fuzzy cluster membership (m = 2) of each walker along the first principal component; green: the dividing line."},
      {"mds", mds_figure(a.mds.coords, ids, a.kmeans.labels, labels),
       "Classical MDS map of D, equal aspect: colour is the walker's label, the marker its k-means cluster."},
      {"rt_histogram", rt_histogram_figure(s.selection.rts_s), "Response times (second click) of the counted trials."},
      {"coverage", coverage_figure(a.counts.shown), "Pair coverage: how many trials showed each pair of walkers."}};
  std::vector<ReportFigure> figures;
  for (const auto& [stem, chart, caption] : charts) {
    auto f = plot::write_figure(chart, (dir / stem).string());
    if (!f) return f.error();
    figures.push_back({stem, caption, f->png, f->width});
  }
  return write_file(dir / "report.html", report_html(s, figures));
}

}  // namespace plm::analysis
