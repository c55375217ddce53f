#include "metric/perceptual_matrix.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace plm {

Result<PerceptualMatrix> load_perceptual_matrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) return InputError{path, "", "cannot open matrix file"};
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    return InputError{path, "byte " + std::to_string(e.byte), "not valid JSON"};
  }
  auto err = [&](const std::string& key, const std::string& msg) { return InputError{path, "key " + key, msg}; };
  if (!j.is_object()) return InputError{path, "", "expected a JSON object with walkers and difference"};
  if (!j.contains("walkers") || !j["walkers"].is_array() || j["walkers"].size() < 3)
    return err("walkers", "expected a list of at least 3 walker ids");
  PerceptualMatrix m;
  std::set<std::string> seen;
  for (size_t i = 0; i < j["walkers"].size(); ++i) {
    const auto& w = j["walkers"][i];
    const std::string key = "walkers[" + std::to_string(i) + "]";
    if (!w.is_string()) return err(key, "walker id must be a string");
    if (!seen.insert(w.get<std::string>()).second) return err(key, "duplicate walker '" + w.get<std::string>() + "'");
    m.walkers.push_back(w.get<std::string>());
  }
  const size_t n = m.walkers.size();
  if (!j.contains("difference") || !j["difference"].is_array()) return err("difference", "expected a matrix (list of rows)");
  const auto& d = j["difference"];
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
  if (j.contains("reliability")) {
    const auto& r = j["reliability"];
    if (r.is_number()) m.noise_ceiling = r.get<double>();
    else if (r.is_object() && r.contains("spearman_brown") && r["spearman_brown"].is_number())
      m.noise_ceiling = r["spearman_brown"].get<double>();
  }
  return m;
}

}  // namespace plm
