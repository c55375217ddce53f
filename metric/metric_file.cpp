// Version 1 files (a top-level "c" that the distance used to include) load
// with that c read as the calibration: the distance itself has d(a, a) = 0.
// Metric files (JSON, docs/plm-fit.md):
//   {"format":"plm-metric","version":2,
//    "terms":[{"component":"angles","shaping":"sigmoid","n":1,"scale":1,"weights":{"head":0.1,...}}],
//    "calibration":{"c":0.2,"slope":1}, "groups":{"head":["head"],...}, "skeleton":"mannequin" | [joint names],
//    "samples_per_cycle":100, "stimulus_set_hash":"...", "fit":{"difference":..,"rmse":..,...}}
#include <cmath>
#include <fstream>
#include <sstream>

#include "metric/metric.h"

namespace plm {

namespace {

using ojson = nlohmann::ordered_json;

bool is_mannequin(const std::vector<std::string>& names) {
  return names.empty() || names == mannequin_skeleton().names;
}

std::string index_key(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

}  // namespace

std::vector<std::string> Metric::joint_names() const {
  return skeleton_joints.empty() ? mannequin_skeleton().names : skeleton_joints;
}

std::string Metric::skeleton_mismatch(const Skeleton& skeleton) const {
  const std::vector<std::string> names = joint_names();
  if (skeleton.names.size() != names.size())
    return "metric is for a skeleton of " + std::to_string(names.size()) + " joints, walkers have " +
           std::to_string(skeleton.names.size());
  for (size_t j = 0; j < names.size(); ++j)
    if (skeleton.names[j] != names[j])
      return "metric joint " + std::to_string(j) + " is '" + names[j] + "', walkers have '" + skeleton.names[j] + "'";
  return "";
}

namespace {

// The file's layout, keys in a readable order.
ojson to_ordered(const Metric& m) {
  ojson j;
  j["format"] = "plm-metric";
  j["version"] = 2;
  const std::vector<std::string> names = m.joint_names();
  if (is_mannequin(m.skeleton_joints)) j["skeleton"] = "mannequin";
  else j["skeleton"] = m.skeleton_joints;
  j["samples_per_cycle"] = m.samples_per_cycle;
  j["stimulus_set_hash"] = m.stimulus_set_hash;
  j["calibration"] = {{"c", m.calibration_c}, {"slope", m.calibration_slope},
                      {"meaning", "perceived difference D = 1 - chosen/shown is about c + slope * d; never part of d"}};
  ojson terms = ojson::array();
  for (const MetricTerm& t : m.terms) {
    ojson jt;
    jt["component"] = to_string(t.component);
    jt["shaping"] = to_string(t.shaping);
    jt["n"] = t.n;
    jt["scale"] = t.scale;
    ojson w = ojson::object();
    for (int g = 0; g < m.groups.group_count(); ++g)
      w[m.groups.names[g]] = g < static_cast<int>(t.group_weights.size()) ? t.group_weights[g] : 0.0;
    jt["weights"] = w;
    terms.push_back(jt);
  }
  j["terms"] = terms;
  ojson g = ojson::object();
  for (int i = 0; i < m.groups.group_count(); ++i) {
    ojson list = ojson::array();
    for (int k : m.groups.joints[i]) list.push_back(names.at(k));
    g[m.groups.names[i]] = list;
  }
  j["groups"] = g;
  j["fit"] = ojson::parse(m.fit.dump());
  return j;
}

}  // namespace

nlohmann::json Metric::to_json() const { return nlohmann::json::parse(to_ordered(*this).dump()); }

Status Metric::save(const std::string& path) const {
  std::ofstream out(path);
  if (!out) return InputError{path, "", "cannot open for writing"};
  out << to_ordered(*this).dump(2) << "\n";
  if (!out) return InputError{path, "", "write failed"};
  return Ok{};
}

namespace {
Result<Metric> parse_metric(const ojson& j, const std::string& file);
}

Result<Metric> Metric::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return InputError{path, "", "cannot open metric file"};
  std::stringstream ss;
  ss << in.rdbuf();
  // Order-preserving: the weights are indexed by the order of "groups".
  ojson j;
  try {
    j = ojson::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    return InputError{path, "byte " + std::to_string(e.byte), "not valid JSON"};
  }
  return parse_metric(j, path);
}

Result<Metric> Metric::from_json(const nlohmann::json& j, const std::string& file) {
  return parse_metric(ojson::parse(j.dump()), file);
}

namespace {
Result<Metric> parse_metric(const ojson& j, const std::string& file) {
  auto err = [&](const std::string& key, const std::string& msg) { return InputError{file, "key " + key, msg}; };
  if (!j.is_object()) return InputError{file, "", "metric file must hold a JSON object"};
  if (!j.contains("format") || j["format"] != "plm-metric") return err("format", "expected \"plm-metric\"");
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      (j["version"].get<int>() != 1 && j["version"].get<int>() != 2))
    return err("version", "unsupported version (expected 1 or 2)");
  const int version = j["version"].get<int>();
  Metric m;
  // Skeleton: "mannequin" or a list of joint names.
  if (j.contains("skeleton")) {
    const auto& s = j["skeleton"];
    if (s.is_string()) {
      if (s.get<std::string>() != "mannequin") return err("skeleton", "unknown skeleton '" + s.get<std::string>() + "'");
    } else if (s.is_array()) {
      for (size_t i = 0; i < s.size(); ++i) {
        if (!s[i].is_string()) return err(index_key("skeleton", i), "joint name must be a string");
        m.skeleton_joints.push_back(s[i].get<std::string>());
      }
      if (m.skeleton_joints.empty()) return err("skeleton", "empty joint list");
      if (is_mannequin(m.skeleton_joints)) m.skeleton_joints.clear();
    } else {
      return err("skeleton", "expected \"mannequin\" or a list of joint names");
    }
  }
  const std::vector<std::string> names = m.joint_names();
  auto joint_index = [&](const std::string& n) {
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] == n) return static_cast<int>(k);
    return -1;
  };
  // Groups: {name: [joint names]}; default the mannequin's nine.
  if (j.contains("groups")) {
    const auto& g = j["groups"];
    if (!g.is_object() || g.empty()) return err("groups", "expected an object {group: [joint names]}");
    m.groups = WeightGroups{};
    for (auto it = g.begin(); it != g.end(); ++it) {
      const std::string key = "groups." + it.key();
      if (!it.value().is_array() || it.value().empty()) return err(key, "expected a non-empty list of joint names");
      std::vector<int> idx;
      for (size_t i = 0; i < it.value().size(); ++i) {
        const auto& n = it.value()[i];
        if (!n.is_string()) return err(index_key(key, i), "joint name must be a string");
        const int k = joint_index(n.get<std::string>());
        if (k < 0) return err(index_key(key, i), "joint '" + n.get<std::string>() + "' is not in the skeleton");
        idx.push_back(k);
      }
      m.groups.names.push_back(it.key());
      m.groups.joints.push_back(idx);
    }
  } else if (!m.skeleton_joints.empty()) {
    return err("groups", "required when the skeleton is not the mannequin");
  }
  if (version == 1) {
    if (!j.contains("c") || !j["c"].is_number() || !std::isfinite(j["c"].get<double>()))
      return err("c", "expected a finite number");
    m.calibration_c = j["c"].get<double>();
  } else if (j.contains("calibration")) {
    const auto& cal = j["calibration"];
    if (!cal.is_object()) return err("calibration", "expected {\"c\": number, \"slope\": number}");
    for (const char* k : {"c", "slope"}) {
      if (!cal.contains(k)) continue;
      if (!cal[k].is_number() || !std::isfinite(cal[k].get<double>()))
        return err(std::string("calibration.") + k, "expected a finite number");
    }
    m.calibration_c = cal.value("c", 0.0);
    m.calibration_slope = cal.value("slope", 1.0);
  }
  if (j.contains("samples_per_cycle")) {
    if (!j["samples_per_cycle"].is_number_integer() || j["samples_per_cycle"].get<int>() < 2 ||
        j["samples_per_cycle"].get<int>() > 100000)
      return err("samples_per_cycle", "expected an integer in [2, 100000]");
    m.samples_per_cycle = j["samples_per_cycle"].get<int>();
  }
  if (j.contains("stimulus_set_hash")) {
    if (!j["stimulus_set_hash"].is_string()) return err("stimulus_set_hash", "expected a string");
    m.stimulus_set_hash = j["stimulus_set_hash"].get<std::string>();
  }
  if (j.contains("fit")) m.fit = nlohmann::json::parse(j["fit"].dump());
  if (!j.contains("terms") || !j["terms"].is_array() || j["terms"].empty())
    return err("terms", "expected a non-empty list of terms");
  for (size_t i = 0; i < j["terms"].size(); ++i) {
    const auto& t = j["terms"][i];
    const std::string key = index_key("terms", i);
    if (!t.is_object()) return err(key, "expected an object");
    MetricTerm term;
    if (!t.contains("component") || !t["component"].is_string() ||
        !parse_component(t["component"].get<std::string>(), term.component))
      return err(key + ".component", "expected angles, positions or velocities");
    if (!t.contains("shaping") || !t["shaping"].is_string() || !parse_shaping(t["shaping"].get<std::string>(), term.shaping))
      return err(key + ".shaping", "expected squared, manhattan, sigmoid or power");
    for (const char* p : {"n", "scale"}) {
      if (!t.contains(p)) continue;
      if (!t[p].is_number() || !std::isfinite(t[p].get<double>()) || t[p].get<double>() <= 0)
        return err(key + "." + p, "expected a positive finite number");
    }
    term.n = t.value("n", 1.0);
    term.scale = t.value("scale", 1.0);
    if (!t.contains("weights") || !t["weights"].is_object()) return err(key + ".weights", "expected {group: weight}");
    for (auto it = t["weights"].begin(); it != t["weights"].end(); ++it) {
      bool known = false;
      for (const auto& g : m.groups.names) known = known || g == it.key();
      if (!known) return err(key + ".weights." + it.key(), "no such weight group in this metric");
    }
    for (const std::string& g : m.groups.names) {
      if (!t["weights"].contains(g)) return err(key + ".weights", "missing weight for group '" + g + "'");
      const auto& w = t["weights"][g];
      if (!w.is_number() || !std::isfinite(w.get<double>()) || w.get<double>() < 0)
        return err(key + ".weights." + g, "expected a finite weight >= 0");
      term.group_weights.push_back(w.get<double>());
    }
    m.terms.push_back(term);
  }
  return m;
}

}  // namespace

}  // namespace plm
