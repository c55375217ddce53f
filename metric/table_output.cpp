#include "metric/table_output.h"

#include <sstream>

#include "plot/html.h"

namespace plm {

namespace {

using plot::fmt;

// Shape parameter with its at-bound mark.
std::string param(const FitCell& c) {
  if (c.shaping == Shaping::power) return "n=" + fmt(c.n, "%.3g") + (c.n_at_bound ? " (at bound)" : "");
  if (c.fit_scale) {
    std::string s = "s=";
    for (size_t i = 0; i < c.scales.size(); ++i) s += (i ? "/" : "") + fmt(c.scales[i], "%.3g");
    return s + (c.scale_at_bound ? " (at bound)" : "");
  }
  return "";
}

// Weight k·G+g as text: "out" when left out, a trailing "?" when not identified.
std::string weight(const FitCell& c, int index) {
  if (index < static_cast<int>(c.excluded.size()) && c.excluded[index]) return "out";
  std::string s = fmt(c.w[index], "%.3g");
  if (index < static_cast<int>(c.not_identified.size()) && c.not_identified[index]) s += "?";
  return s;
}

std::string share(const FitCell& c, int index) {
  if (index < static_cast<int>(c.excluded.size()) && c.excluded[index]) return "out";
  return index < static_cast<int>(c.standardised.size()) ? fmt(c.standardised[index], "%.3f") : "";
}

std::string interval(const std::array<double, 2>& iv, const char* f) {
  return "[" + fmt(iv[0], f) + ", " + fmt(iv[1], f) + "]";
}

bool choice(const FitTable& t) { return t.model == FitModel::choice; }

std::string pad(const std::string& s, size_t w) { return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' '); }

// The figure columns of one cell, as (header, value) pairs, per method.
std::vector<std::pair<std::string, std::string>> figures(const FitTable& t, const FitCell& c) {
  const bool cv = t.cross_validated;
  if (choice(t))
    return {{"NLL", fmt(c.nll, "%.1f")},
            {"AIC", fmt(c.aic, "%.1f")},
            {"acc", fmt(c.accuracy, "%.3f")},
            {"CV NLL/trial", cv ? fmt(c.cv_nll, "%.4f") + " ±" + fmt(c.cv_nll_se, "%.4f") : "n/a"},
            {"CV acc", cv ? fmt(c.cv_accuracy, "%.3f") : "n/a"},
            {cv ? "Δ CV NLL [95%]" : "Δ NLL/trial [95%]", fmt(c.delta, "%+.4f") + " " + interval(c.delta_interval, "%+.4f")},
            {"lapse", fmt(c.lapse, "%.3f") + (c.lapse_at_bound ? " (at bound)" : "")},
            {"starts at best", fmt(100 * c.starts_at_best, "%.0f%%")},
            {"n / s", param(c)},
            {"r", fmt(c.pearson, "%.3f")},
            {"ρ", fmt(c.spearman, "%.3f")}};
  return {{"difference", fmt(c.difference, "%.4f")},
          {"RMSE", fmt(c.rmse, "%.4f")},
          {"r", fmt(c.pearson, "%.3f")},
          {"ρ", fmt(c.spearman, "%.3f")},
          {"CV RMSE", cv ? fmt(c.cv_rmse, "%.4f") : "n/a"},
          {cv ? "Δ CV RMSE [95%]" : "Δ RMSE [95%]", fmt(c.delta, "%+.4f") + " " + interval(c.delta_interval, "%+.4f")},
          {"n / s", param(c)},
          {"c", fmt(c.c, "%.3g")}};
}

std::string summary_line(const FitTable& t) {
  std::ostringstream o;
  if (choice(t)) {
    o << t.trials << " trials of " << t.participants << " participants over " << t.pairs.size() << " pairs ("
      << t.missing_pairs << " never shown), N = " << t.samples << ", " << t.choice_options.starts
      << " starts, seed " << t.choice_options.seed << "; chance NLL/trial " << fmt(t.chance_nll, "%.4f")
      << ", chance accuracy " << fmt(1.0 / 6.0, "%.3f");
    if (t.agreement_ceiling) o << ", participants' agreement ceiling " << fmt(*t.agreement_ceiling, "%.3f");
  } else {
    o << t.pairs.size() << " pairs (" << t.missing_pairs << " missing), N = " << t.samples << ", "
      << t.options.starts << " starts, seed " << t.options.seed << ", method "
      << (t.options.method == FitMethod::exact ? "exact" : "gd");
  }
  return o.str();
}

std::string best_line(const FitTable& t) {
  if (t.cells.empty()) return "";
  return std::string("best (") + (choice(t) ? "AIC" : "difference") + "): " + t.cells[t.best].name +
         "; best (" + (choice(t) ? "held-out NLL" : "CV RMSE") + "): " + t.cells[t.best_cv].name +
         ". Δ: each cell against the held-out best, 95 % interval by resampling " +
         (choice(t) ? "participants" : "walkers") + "; an interval that contains 0 is no real difference.";
}

}  // namespace

std::string table_text(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  o << "method: " << to_string(t.model) << (choice(t) ? " (trial-level choice model)" : " (the paper's fit of D)")
    << "\n";
  // Figures: column widths from the content.
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> head = {"cell"};
  for (const auto& [h, v] : figures(t, t.cells.empty() ? FitCell{} : t.cells[0])) head.push_back(h);
  rows.push_back(head);
  for (size_t i = 0; i < t.cells.size(); ++i) {
    std::vector<std::string> r = {t.cells[i].name + (static_cast<int>(i) == t.best ? " *" : "")};
    for (const auto& [h, v] : figures(t, t.cells[i])) r.push_back(v);
    rows.push_back(r);
  }
  std::vector<size_t> width(head.size(), 0);
  for (const auto& r : rows)
    for (size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size() + 1);
  for (const auto& r : rows) {
    for (size_t k = 0; k < r.size(); ++k) o << pad(r[k], width[k]);
    o << "\n";
  }
  // Weights: raw, then standardised (each group's share of the variance of d over pairs).
  for (int kind = 0; kind < 2; ++kind) {
    o << "\n" << (kind == 0 ? "weights (raw; ? = not identified, out = left out)" : "standardised weights (share of the variance of d over pairs)") << "\n";
    o << pad("cell", 33);
    for (const auto& g : t.groups.names) o << pad(g.substr(0, 9), 10);
    o << "\n";
    for (const FitCell& c : t.cells)
      for (size_t k = 0; k < c.components.size(); ++k) {
        o << pad(k == 0 ? c.name : "", 22) << pad(c.components.size() > 1 ? to_string(c.components[k]) : "", 11);
        for (int g = 0; g < G; ++g)
          o << pad(kind == 0 ? weight(c, static_cast<int>(k) * G + g) : share(c, static_cast<int>(k) * G + g), 10);
        o << "\n";
      }
  }
  o << "\n" << summary_line(t) << "\n" << best_line(t) << "\n";
  if (!t.cells.empty()) {
    const FitCell& b = t.cells[t.best];
    if (!b.w_interval.empty()) {
      o << "bootstrap 95% intervals (" << t.bootstrap << " resamples of " << t.bootstrap_unit << "), " << b.name << ":";
      for (size_t k = 0; k < b.components.size(); ++k)
        for (int g = 0; g < G; ++g) {
          const int i = static_cast<int>(k) * G + g;
          if (i < static_cast<int>(b.excluded.size()) && b.excluded[i]) continue;
          o << " " << (b.components.size() > 1 ? std::string(to_string(b.components[k])).substr(0, 1) + ":" : "")
            << t.groups.names[g] << " " << weight(b, i) << " " << interval(b.w_interval[i], "%.3g");
        }
      o << "\n";
    }
  }
  for (const std::string& n : t.notes) o << "note: " << n << "\n";
  if (t.noise_ceiling) o << "noise ceiling (split-half, Spearman-Brown): " << fmt(*t.noise_ceiling, "%.3f") << "\n";
  return o.str();
}

std::string table_markdown(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  o << "| cell |";
  for (const auto& [h, v] : figures(t, FitCell{})) o << " " << h << " |";
  for (const auto& g : t.groups.names) o << " " << g << " |";
  o << "\n|---|";
  for (size_t k = 0; k < figures(t, FitCell{}).size(); ++k) o << "---:|";
  for (int g = 0; g < G; ++g) o << "---:|";
  o << "\n";
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const FitCell& c = t.cells[i];
    o << "| " << (static_cast<int>(i) == t.best ? "**" + c.name + "**" : c.name) << " |";
    for (const auto& [h, v] : figures(t, c)) o << " " << v << " |";
    for (int g = 0; g < G; ++g) {
      std::string cell;
      for (size_t k = 0; k < c.components.size(); ++k)
        cell += (k ? " / " : "") + weight(c, static_cast<int>(k) * G + g) + " (" +
                share(c, static_cast<int>(k) * G + g) + ")";
      o << " " << cell << " |";
    }
    o << "\n";
  }
  o << "\n" << summary_line(t) << ". " << best_line(t)
    << " Weights: raw (standardised share in brackets); all-three cells list angle / position / velocity; "
       "`?` = not identified (bootstrap interval wider than "
    << fmt(kNotIdentifiedFactor, "%.0f") << "× the weight), `out` = left out (no difference between walkers).\n";
  for (const std::string& n : t.notes) o << "\n- " << n;
  o << "\n";
  return o.str();
}

std::string table_csv(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  o << "cell,components,shaping,difference,rmse,pearson,spearman,cv_rmse,n,scale_angles,scale_positions,scale_velocities,c";
  o << ",model,slope,nll,aic,accuracy,cv_nll_per_trial,cv_nll_se,cv_accuracy,lapse,delta,delta_low,delta_high,"
       "n_at_bound,scale_at_bound,lapse_at_bound";
  const Component all[] = {Component::angles, Component::positions, Component::velocities};
  for (const char* kind : {"weight", "standardised", "not_identified"})
    for (Component k : all)
      for (const auto& g : t.groups.names) o << "," << kind << "_" << to_string(k) << "_" << g;
  o << "\n";
  for (const FitCell& c : t.cells) {
    std::string comps;
    for (size_t k = 0; k < c.components.size(); ++k) comps += (k ? "+" : "") + std::string(to_string(c.components[k]));
    o << c.name << "," << comps << "," << to_string(c.shaping) << (c.fit_scale ? "-scaled" : "") << ","
      << fmt(c.difference, "%.6g") << "," << fmt(c.rmse, "%.6g") << "," << fmt(c.pearson, "%.6g") << ","
      << fmt(c.spearman, "%.6g") << "," << (choice(t) ? "" : fmt(c.cv_rmse, "%.6g")) << ","
      << (c.shaping == Shaping::power ? fmt(c.n, "%.6g") : "");
    for (Component k : all) {
      o << ",";
      for (size_t s = 0; s < c.components.size(); ++s)
        if (c.components[s] == k) o << fmt(c.scales[s], "%.6g");
    }
    o << "," << fmt(c.c, "%.6g") << "," << to_string(t.model) << "," << fmt(c.slope, "%.6g");
    if (choice(t))
      o << "," << fmt(c.nll, "%.6g") << "," << fmt(c.aic, "%.6g") << "," << fmt(c.accuracy, "%.6g") << ","
        << fmt(c.cv_nll, "%.6g") << "," << fmt(c.cv_nll_se, "%.6g") << "," << fmt(c.cv_accuracy, "%.6g") << ","
        << fmt(c.lapse, "%.6g");
    else
      o << ",,,,,,,";
    o << "," << fmt(c.delta, "%.6g") << "," << fmt(c.delta_interval[0], "%.6g") << ","
      << fmt(c.delta_interval[1], "%.6g") << "," << c.n_at_bound << "," << c.scale_at_bound << ","
      << (choice(t) && c.lapse_at_bound);
    for (int kind = 0; kind < 3; ++kind)
      for (Component k : all)
        for (int g = 0; g < G; ++g) {
          o << ",";
          for (size_t s = 0; s < c.components.size(); ++s) {
            if (c.components[s] != k) continue;
            const size_t i = s * G + g;
            if (kind == 0) o << fmt(c.w[i], "%.6g");
            else if (kind == 1 && i < c.standardised.size()) o << fmt(c.standardised[i], "%.6g");
            else if (kind == 2) o << (i < c.not_identified.size() && c.not_identified[i] ? 1 : 0);
          }
        }
    o << "\n";
  }
  return o.str();
}

nlohmann::json table_json(const FitTable& t) {
  nlohmann::json j;
  const int G = t.groups.group_count();
  j["model"] = to_string(t.model);
  j["walkers"] = t.walkers;
  j["pairs"] = t.pairs.size();
  j["missing_pairs"] = t.missing_pairs;
  j["samples_per_cycle"] = t.samples;
  j["starts"] = choice(t) ? t.choice_options.starts : t.options.starts;
  j["seed"] = choice(t) ? t.choice_options.seed : t.options.seed;
  j["method"] = t.options.method == FitMethod::exact ? "exact" : "gd";
  j["stimulus_set_hash"] = t.stimulus_set_hash;
  j["groups"] = t.groups.names;
  j["notes"] = t.notes;
  j["bootstrap"] = {{"resamples", t.bootstrap}, {"unit", t.bootstrap_unit}};
  j["not_identified_factor"] = kNotIdentifiedFactor;
  if (t.noise_ceiling) j["noise_ceiling"] = *t.noise_ceiling;
  if (choice(t)) {
    j["trials"] = t.trials;
    j["participants"] = t.participants;
    j["chance_nll_per_trial"] = t.chance_nll;
    j["chance_accuracy"] = 1.0 / 6.0;
    j["lapse"] = t.choice_options.lapse < 0 ? nlohmann::json("fitted") : nlohmann::json(t.choice_options.lapse);
    if (t.agreement_ceiling) j["agreement_ceiling"] = *t.agreement_ceiling;
  }
  j["best"] = t.cells.empty() ? "" : t.cells[t.best].name;
  j["best_cv"] = t.cells.empty() ? "" : t.cells[t.best_cv].name;
  j["seconds"] = {{"features", t.time.features}, {"precompute", t.time.precompute},
                  {"outer_tables", t.time.outer_tables}, {"align", t.time.align}, {"nnls", t.time.nnls},
                  {"cv", t.time.cv}, {"bootstrap", t.time.bootstrap}, {"total", t.time.total}};
  nlohmann::json cells = nlohmann::json::array();
  for (const FitCell& c : t.cells) {
    nlohmann::json jc = {{"cell", c.name},           {"shaping", to_string(c.shaping)}, {"fit_scale", c.fit_scale},
                         {"difference", c.difference}, {"rmse", c.rmse},                {"pearson", c.pearson},
                         {"spearman", c.spearman},   {"c", c.c},                        {"slope", c.slope},
                         {"parameters", c.parameters}, {"delta", c.delta},              {"delta_interval_95", c.delta_interval},
                         {"n_at_bound", c.n_at_bound}, {"scale_at_bound", c.scale_at_bound}};
    if (choice(t)) {
      jc["nll"] = c.nll;
      jc["aic"] = c.aic;
      jc["accuracy"] = c.accuracy;
      jc["cv_nll_per_trial"] = c.cv_nll;
      jc["cv_nll_se"] = c.cv_nll_se;
      jc["cv_accuracy"] = c.cv_accuracy;
      jc["lapse"] = c.lapse;
      jc["lapse_at_bound"] = c.lapse_at_bound;
      jc["starts_at_best"] = c.starts_at_best;
      nlohmann::json cal = nlohmann::json::array();
      for (const auto& b : c.calibration) cal.push_back({{"predicted", b[0]}, {"observed", b[1]}, {"count", b[2]}});
      jc["calibration"] = cal;
    } else {
      jc["cv_rmse"] = c.cv_rmse;
    }
    if (c.shaping == Shaping::power) jc["n"] = c.n;
    nlohmann::json weights, standardised, scales, iv, flags = nlohmann::json::object();
    for (size_t k = 0; k < c.components.size(); ++k) {
      const std::string name = to_string(c.components[k]);
      scales[name] = c.scales[k];
      for (int g = 0; g < G; ++g) {
        const size_t i = k * G + g;
        const std::string& gn = t.groups.names[g];
        weights[name][gn] = c.w[i];
        if (i < c.standardised.size()) standardised[name][gn] = c.standardised[i];
        if (!c.w_interval.empty()) iv[name][gn] = {c.w_interval[i][0], c.w_interval[i][1]};
        if (i < c.excluded.size() && c.excluded[i]) flags[name][gn] = "left out";
        else if (i < c.not_identified.size() && c.not_identified[i]) flags[name][gn] = "not identified";
      }
    }
    jc["scale"] = scales;
    jc["weights"] = weights;
    jc["standardised_weights"] = standardised;
    jc["weight_flags"] = flags;
    if (!c.w_interval.empty()) jc["weight_intervals_95"] = iv;
    jc["predicted"] = c.predicted;
    jc["distance"] = c.distance;
    cells.push_back(jc);
  }
  j["cells"] = cells;
  nlohmann::json pairs = nlohmann::json::array();
  for (size_t p = 0; p < t.pairs.size(); ++p) {
    const std::string a = t.walkers.empty() ? std::to_string(t.pairs[p].first) : t.walkers[t.pairs[p].first];
    const std::string b = t.walkers.empty() ? std::to_string(t.pairs[p].second) : t.walkers[t.pairs[p].second];
    pairs.push_back({a, b, t.target[p]});
  }
  j["perceived"] = pairs;
  return j;
}

}  // namespace plm
