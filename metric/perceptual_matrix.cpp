#include "metric/perceptual_matrix.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "stimuli/json_reader.h"

namespace plm {

Result<PerceptualMatrix> load_perceptual_matrix(const std::string& path) {
  auto j = read_json_file(path, "matrix file");
  if (!j) return j.error();
  auto err = [&](const std::string& key, const std::string& msg) { return InputError{path, "key " + key, msg}; };
  if (!j->is_object()) return InputError{path, "", "expected a JSON object with walkers and difference"};
  // plm-analyze's matrix.json carries counts, provenance and more: only these keys are read.
  JsonObjectReader r(*j, path, "", UnknownKeys::allowed);
  r.required("walkers").required("difference");
  PerceptualMatrix m;
  r.strings("walkers", m.walkers);
  const nlohmann::json* dp = r.value("difference");
  const nlohmann::json* reliability = r.value("reliability");
  if (auto e = r.finish()) return *e;
  if (m.walkers.size() < 3) return err("walkers", "expected a list of at least 3 walker ids");
  std::set<std::string> seen;
  for (size_t i = 0; i < m.walkers.size(); ++i)
    if (!seen.insert(m.walkers[i]).second) return err("walkers[" + std::to_string(i) + "]", "duplicate walker id");
  const size_t n = m.walkers.size();
  if (!dp->is_array()) return err("difference", "expected a matrix (list of rows)");
  const auto& d = *dp;
  if (d.size() != n) return err("difference", std::to_string(d.size()) + " rows for " + std::to_string(n) + " walkers");
  m.difference.assign(n, std::vector<std::optional<double>>(n));
  for (size_t a = 0; a < n; ++a) {
    const std::string rk = "difference[" + std::to_string(a) + "]";
    if (!d[a].is_array() || d[a].size() != n)
      return err(rk, "row must hold " + std::to_string(n) + " entries");
    for (size_t b = 0; b < n; ++b) {
      const auto& v = d[a][b];
      const std::string key = rk + "[" + std::to_string(b) + "]";
      if (v.is_null()) continue;
      if (v.is_string()) return err(key, "'" + v.get<std::string>() + "' is not a number (use null for a missing pair)");
      if (!v.is_number()) return err(key, "expected a number or null");
      const double x = v.get<double>();
      if (!std::isfinite(x) || x < 0 || x > 1) return err(key, "difference must be a finite number in [0, 1]");
      m.difference[a][b] = x;
    }
  }
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b) {
      const auto &x = m.difference[a][b], &y = m.difference[b][a];
      if (x.has_value() != y.has_value() || (x && std::abs(*x - *y) > 1e-6))
        return err("difference[" + std::to_string(a) + "][" + std::to_string(b) + "]", "matrix is not symmetric");
    }
  // Optional: the analysis' split-half reliability (noise ceiling of any model's correlation).
  if (reliability) {
    const auto& rel = *reliability;
    if (rel.is_number()) m.noise_ceiling = rel.get<double>();
    else if (rel.is_object() && rel.contains("spearman_brown") && rel["spearman_brown"].is_number())
      m.noise_ceiling = rel["spearman_brown"].get<double>();
  }
  return m;
}

}  // namespace plm
