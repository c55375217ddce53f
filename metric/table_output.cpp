#include "metric/table_output.h"

#include <cstdio>
#include <sstream>

namespace plm {

namespace {

std::string fmt(double x, const char* f = "%.4f") {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string param(const FitCell& c) {
  if (c.shaping == Shaping::power) return "n=" + fmt(c.n, "%.3g");
  if (c.fit_scale) {
    std::string s = "s=";
    for (size_t i = 0; i < c.scales.size(); ++i) s += (i ? "/" : "") + fmt(c.scales[i], "%.3g");
    return s;
  }
  return "";
}

// Weight of group g of component slot t, as text.
std::string weight(const FitCell& c, int G, size_t t, int g) { return fmt(c.w[t * G + g], "%.4g"); }

}  // namespace

std::string table_text(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %10s %8s %7s %7s %8s %-16s %9s", "cell", "difference", "rmse", "r", "rho",
                "cv_rmse", "n/scale", "c");
  o << line;
  for (const auto& g : t.groups.names) o << " " << (g.size() > 8 ? g.substr(0, 8) : g) << std::string(g.size() < 8 ? 9 - g.size() : 1, ' ');
  o << "\n";
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const FitCell& c = t.cells[i];
    for (size_t k = 0; k < c.components.size(); ++k) {
      if (k == 0) {
        std::snprintf(line, sizeof line, "%-22s %10.4f %8.4f %7.3f %7.3f %8.4f %-16s %9.4g",
                      (c.name + (static_cast<int>(i) == t.best ? " *" : "")).c_str(), c.difference, c.rmse, c.pearson,
                      c.spearman, c.cv_rmse, param(c).c_str(), c.c);
      } else {
        std::snprintf(line, sizeof line, "%-22s %10s %8s %7s %7s %8s %-16s %9s", "", "", "", "", "", "", "", "");
      }
      o << line;
      for (int g = 0; g < G; ++g) {
        std::string w = weight(c, G, k, g);
        o << " " << w << std::string(w.size() < 9 ? 9 - w.size() : 1, ' ');
      }
      if (c.components.size() > 1) o << " (" << to_string(c.components[k]) << ")";
      o << "\n";
    }
  }
  o << "pairs " << t.pairs.size() << " (missing " << t.missing_pairs << "), samples per cycle " << t.samples
    << ", starts " << t.options.starts << ", seed " << t.options.seed << ", method "
    << (t.options.method == FitMethod::exact ? "exact" : "gd") << "\n";
  if (!t.cells.empty()) {
    o << "best (difference): " << t.cells[t.best].name << "; best (cv rmse): " << t.cells[t.best_cv].name << "\n";
    const FitCell& b = t.cells[t.best];
    if (!b.w_interval.empty()) {
      o << "bootstrap 95% intervals (" << t.bootstrap << " resamples of pairs), " << b.name << ":";
      for (size_t k = 0; k < b.components.size(); ++k)
        for (int g = 0; g < G; ++g) {
          const auto& iv = b.w_interval[k * G + g];
          o << " " << (b.components.size() > 1 ? std::string(to_string(b.components[k])).substr(0, 1) + ":" : "")
            << t.groups.names[g] << " " << fmt(b.w[k * G + g], "%.3g") << " [" << fmt(iv[0], "%.3g") << ", "
            << fmt(iv[1], "%.3g") << "]";
        }
      o << "\n";
    }
  }
  if (t.noise_ceiling) o << "noise ceiling (split-half, Spearman-Brown): " << fmt(*t.noise_ceiling, "%.3f") << "\n";
  return o.str();
}

std::string table_markdown(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  o << "| cell | difference | RMSE | r | ρ | CV RMSE | n / s | c |";
  for (const auto& g : t.groups.names) o << " " << g << " |";
  o << "\n|---|---:|---:|---:|---:|---:|---|---:|";
  for (int g = 0; g < G; ++g) o << "---:|";
  o << "\n";
  for (size_t i = 0; i < t.cells.size(); ++i) {
    const FitCell& c = t.cells[i];
    o << "| " << (static_cast<int>(i) == t.best ? "**" + c.name + "**" : c.name) << " | " << fmt(c.difference) << " | "
      << fmt(c.rmse) << " | " << fmt(c.pearson, "%.3f") << " | " << fmt(c.spearman, "%.3f") << " | " << fmt(c.cv_rmse)
      << " | " << param(c) << " | " << fmt(c.c, "%.4g") << " |";
    for (int g = 0; g < G; ++g) {
      std::string cell;
      for (size_t k = 0; k < c.components.size(); ++k) cell += (k ? " / " : "") + weight(c, G, k, g);
      o << " " << cell << " |";
    }
    o << "\n";
  }
  o << "\n" << t.pairs.size() << " pairs (" << t.missing_pairs << " missing), N = " << t.samples << ", "
    << t.options.starts << " starts, seed " << t.options.seed << ". All-three cells list angle / position / velocity weights.\n";
  return o.str();
}

std::string table_csv(const FitTable& t) {
  std::ostringstream o;
  const int G = t.groups.group_count();
  o << "cell,components,shaping,difference,rmse,pearson,spearman,cv_rmse,n,scale_angles,scale_positions,scale_velocities,c";
  const Component all[] = {Component::angles, Component::positions, Component::velocities};
  for (Component k : all)
    for (const auto& g : t.groups.names) o << ",weight_" << to_string(k) << "_" << g;
  o << "\n";
  for (const FitCell& c : t.cells) {
    std::string comps;
    for (size_t k = 0; k < c.components.size(); ++k) comps += (k ? "+" : "") + std::string(to_string(c.components[k]));
    o << c.name << "," << comps << "," << to_string(c.shaping) << (c.fit_scale ? "-scaled" : "") << ","
      << fmt(c.difference, "%.6g") << "," << fmt(c.rmse, "%.6g") << "," << fmt(c.pearson, "%.6g") << ","
      << fmt(c.spearman, "%.6g") << "," << fmt(c.cv_rmse, "%.6g") << ","
      << (c.shaping == Shaping::power ? fmt(c.n, "%.6g") : "");
    for (Component k : all) {
      o << ",";
      for (size_t s = 0; s < c.components.size(); ++s)
        if (c.components[s] == k) o << fmt(c.scales[s], "%.6g");
    }
    o << "," << fmt(c.c, "%.6g");
    for (Component k : all)
      for (int g = 0; g < G; ++g) {
        o << ",";
        for (size_t s = 0; s < c.components.size(); ++s)
          if (c.components[s] == k) o << fmt(c.w[s * G + g], "%.6g");
      }
    o << "\n";
  }
  return o.str();
}

nlohmann::json table_json(const FitTable& t) {
  nlohmann::json j;
  const int G = t.groups.group_count();
  j["walkers"] = t.walkers;
  j["pairs"] = t.pairs.size();
  j["missing_pairs"] = t.missing_pairs;
  j["samples_per_cycle"] = t.samples;
  j["starts"] = t.options.starts;
  j["seed"] = t.options.seed;
  j["method"] = t.options.method == FitMethod::exact ? "exact" : "gd";
  j["stimulus_set_hash"] = t.stimulus_set_hash;
  j["groups"] = t.groups.names;
  if (t.noise_ceiling) j["noise_ceiling"] = *t.noise_ceiling;
  j["best"] = t.cells.empty() ? "" : t.cells[t.best].name;
  j["best_cv"] = t.cells.empty() ? "" : t.cells[t.best_cv].name;
  j["seconds"] = {{"features", t.time.features}, {"precompute", t.time.precompute},
                  {"outer_tables", t.time.outer_tables}, {"align", t.time.align}, {"nnls", t.time.nnls},
                  {"cv", t.time.cv}, {"bootstrap", t.time.bootstrap}, {"total", t.time.total}};
  nlohmann::json cells = nlohmann::json::array();
  for (const FitCell& c : t.cells) {
    nlohmann::json jc = {{"cell", c.name}, {"shaping", to_string(c.shaping)}, {"fit_scale", c.fit_scale},
                         {"difference", c.difference}, {"rmse", c.rmse}, {"pearson", c.pearson},
                         {"spearman", c.spearman}, {"cv_rmse", c.cv_rmse}, {"c", c.c}};
    if (c.shaping == Shaping::power) jc["n"] = c.n;
    nlohmann::json weights, scales, iv;
    for (size_t k = 0; k < c.components.size(); ++k) {
      const std::string name = to_string(c.components[k]);
      scales[name] = c.scales[k];
      for (int g = 0; g < G; ++g) {
        weights[name][t.groups.names[g]] = c.w[k * G + g];
        if (!c.w_interval.empty()) iv[name][t.groups.names[g]] = {c.w_interval[k * G + g][0], c.w_interval[k * G + g][1]};
      }
    }
    jc["scale"] = scales;
    jc["weights"] = weights;
    if (!c.w_interval.empty()) jc["weight_intervals_95"] = iv;
    jc["predicted"] = c.predicted;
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
