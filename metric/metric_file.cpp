// Version 1 files (a top-level "c" that the distance used to include) load
// with that c read as the calibration: the distance itself has d(a, a) = 0.
// Metric files (JSON, docs/plm-fit.md):
//   {"format":"plm-metric","version":2,
//    "terms":[{"component":"angles","shaping":"sigmoid","n":1,"scale":1,"weights":{"head":0.1,...}}],
//    "calibration":{"c":0.2,"slope":1}, "groups":{"head":["head"],...}, "skeleton":"mannequin" | [joint names],
//    "samples_per_cycle":100, "stimulus_set_hash":"...", "fit":{"difference":..,"rmse":..,...}}
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "metric/metric.h"
#include "stimuli/input_file.h"
#include "stimuli/json_reader.h"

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
  // The fit summary is kept as JSON text in the runtime type; text that is not
  // an object (set by hand) is written as {"text": ...} rather than lost.
  ojson fit = ojson::parse(m.fit.empty() ? "{}" : m.fit, nullptr, false);
  j["fit"] = fit.is_object() ? fit : ojson{{"text", m.fit}};
  return j;
}

}  // namespace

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
  // Order-preserving: the weights are indexed by the order of "groups".
  auto j = read_ordered_json_file(path, "metric file");
  if (!j) return j.error();
  return parse_metric(*j, path);
}

namespace {
// "skeleton": "mannequin" or a list of joint names.
void read_skeleton_names(OrderedJsonObjectReader& r, Metric& m) {
  const ojson* s = r.value("skeleton");
  if (!s) return;
  if (s->is_string()) {
    if (s->get<std::string>() != "mannequin") r.fail("skeleton", "unknown skeleton (expected \"mannequin\" or a list of joint names)");
    return;
  }
  if (!s->is_array()) return r.fail("skeleton", "expected \"mannequin\" or a list of joint names");
  r.strings("skeleton", m.skeleton_joints);
  if (!r.failed() && m.skeleton_joints.empty()) r.fail("skeleton", "empty joint list");
  if (is_mannequin(m.skeleton_joints)) m.skeleton_joints.clear();
}

// "groups": {name: [joint names]}; absent = the mannequin's nine.
void read_groups(OrderedJsonObjectReader& r, Metric& m) {
  const ojson* g = r.value("groups");
  if (!g) {
    if (!m.skeleton_joints.empty()) r.fail("groups", "required when the skeleton is not the mannequin");
    return;
  }
  if (!g->is_object() || g->empty()) return r.fail("groups", "expected an object {group: [joint names]}");
  const std::vector<std::string> names = m.joint_names();
  m.groups = WeightGroups{};
  for (auto it = g->begin(); it != g->end() && !r.failed(); ++it) {
    const std::string key = "groups." + it.key();
    if (!it.value().is_array() || it.value().empty()) return r.fail(key, "expected a non-empty list of joint names");
    std::vector<int> idx;
    for (size_t i = 0; i < it.value().size(); ++i) {
      const auto& n = it.value()[i];
      if (!n.is_string()) return r.fail(index_key(key, i), "joint name must be a string");
      const auto k = std::find(names.begin(), names.end(), n.get<std::string>());
      if (k == names.end())
        return r.fail(index_key(key, i), "joint '" + printable(n.get<std::string>().substr(0, 40)) + "' is not in the skeleton");
      idx.push_back(int(k - names.begin()));
    }
    m.groups.names.push_back(it.key());
    m.groups.joints.push_back(idx);
  }
}

// One entry of "terms": component, shaping, n, scale and a weight per group.
void read_term(OrderedJsonObjectReader& t, const Metric& m, MetricTerm& term) {
  t.required("component").required("shaping").required("weights");
  std::string component, shaping;
  t.string("component", component);
  if (t.has("component") && !t.failed() && !parse_component(component, term.component))
    t.fail("component", "expected angles, positions or velocities");
  t.string("shaping", shaping);
  if (t.has("shaping") && !t.failed() && !parse_shaping(shaping, term.shaping))
    t.fail("shaping", "expected squared, manhattan, sigmoid or power");
  t.number("n", term.n, 1e-12, 1e12);
  t.number("scale", term.scale, 1e-12, 1e12);
  t.object("weights", [&](OrderedJsonObjectReader& w) {
    for (const std::string& g : m.groups.names) {
      double x = 0;
      if (!w.has(g)) w.fail(g, "missing weight for this group");
      w.number(g, x, 0, 1e300);
      term.group_weights.push_back(x);
    }
    // A weight for a group the metric does not define is a mistake, not extra data.
    if (const ojson* all = t.value("weights"))
      for (auto it = all->begin(); it != all->end(); ++it)
        if (std::find(m.groups.names.begin(), m.groups.names.end(), it.key()) == m.groups.names.end())
          w.fail(it.key(), "no such weight group in this metric");
  });
}

Result<Metric> parse_metric(const ojson& j, const std::string& file) {
  if (!j.is_object()) return InputError{file, "", "metric file must hold a JSON object"};
  if (!j.contains("format") || j["format"] != "plm-metric") return InputError{file, "key format", "expected \"plm-metric\""};
  // Metric files carry the fit's record and provenance, which the metric does not read.
  OrderedJsonObjectReader r(j, file, "", UnknownKeys::allowed);
  r.required("version").required("terms");
  r.ignore("format");
  int version = 0;
  r.integer("version", version, 1, 2);
  Metric m;
  read_skeleton_names(r, m);
  read_groups(r, m);
  if (version == 1) r.required("c").number("c", m.calibration_c, -1e300, 1e300);
  else
    r.object("calibration", [&](OrderedJsonObjectReader& cal) {
      cal.number("c", m.calibration_c, -1e300, 1e300);
      cal.number("slope", m.calibration_slope, -1e300, 1e300);
      cal.ignore("meaning");
    });
  r.integer("samples_per_cycle", m.samples_per_cycle, 2, 100000);
  r.string("stimulus_set_hash", m.stimulus_set_hash);
  if (const ojson* fit = r.value("fit")) {
    if (!fit->is_object()) r.fail("fit", "expected an object");
    else m.fit = fit->dump();
  }
  if (const ojson* t = r.value("terms"); t && !r.failed() && (!t->is_array() || t->empty()))
    return InputError{file, "key terms", "expected a non-empty list of terms"};
  r.objects("terms", [&](OrderedJsonObjectReader& t, const std::string&) {
    MetricTerm term;
    read_term(t, m, term);
    m.terms.push_back(term);
  });
  if (auto e = r.finish()) return *e;
  return m;
}

}  // namespace

}  // namespace plm
