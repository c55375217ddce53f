#include "experiment/demographics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "stimuli/input_file.h"

namespace plm::experiment {
namespace {

std::string short_number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string quoted_list(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + printable(v[i].substr(0, 80)) + "\"";
  return s;
}

// An empty (or all-blank) text is no answer, as an empty input box is.
bool blank(const nlohmann::json& v) {
  if (!v.is_string()) return false;
  const auto& s = v.get_ref<const std::string&>();
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
}

bool no_answer(const nlohmann::json& v) { return v.is_null() || blank(v); }

}  // namespace

const char* to_string(FieldKind k) {
  switch (k) {
    case FieldKind::text: return "text";
    case FieldKind::number: return "number";
    case FieldKind::choice: return "choice";
  }
  return "text";
}

std::vector<DemographicField> default_demographic_fields() {
  DemographicField age{"age", "Age (years)", FieldKind::number, 18, 120, {}, false};
  DemographicField gender{"gender", "Gender", FieldKind::choice, 0, 0,
                          {"female", "male", "diverse", "prefer not to say"}, false};
  DemographicField hand{"handedness", "Handedness", FieldKind::choice, 0, 0, {"left", "right", "ambidextrous"}, false};
  DemographicField vision{"vision", "Vision", FieldKind::choice, 0, 0, {"normal", "corrected-to-normal", "other"},
                          false};
  for (auto* f : {&gender, &hand, &vision}) {
    f->min = -std::numeric_limits<double>::infinity();
    f->max = std::numeric_limits<double>::infinity();
  }
  return {age, gender, hand, vision};
}

void read_demographic_fields(JsonObjectReader& config, const std::string& key, std::vector<DemographicField>& out) {
  if (!config.has(key)) return;
  std::vector<DemographicField> fields;
  config.objects(key, [&](JsonObjectReader& r, const std::string&) {
    DemographicField f;
    r.required("name");
    r.string("name", f.name);
    if (r.has("name") && !r.failed() && !valid_name(f.name))
      return r.fail("name", "expected a letter followed by letters, digits or '_' (at most 64), found \"" +
                                printable(f.name.substr(0, 64)) + "\"");
    for (const auto& other : fields)
      if (other.name == f.name) return r.fail("name", "field \"" + f.name + "\" is asked twice");
    r.string("label", f.label);
    if (f.label.empty()) f.label = f.name;
    r.boolean("required", f.required);
    std::string kind = "text";
    r.string("kind", kind);
    if (kind == "number") {
      f.kind = FieldKind::number;
      r.number("min", f.min, -1e15, 1e15);
      r.number("max", f.max, -1e15, 1e15);
      if (f.min > f.max) return r.fail("max", "must not be below min (" + short_number(f.min) + ")");
    } else if (kind == "choice") {
      f.kind = FieldKind::choice;
      r.required("options");
      r.strings("options", f.options);
      if (r.has("options") && !r.failed() && f.options.empty()) return r.fail("options", "expected at least one option");
      for (size_t i = 0; i < f.options.size(); ++i) {
        if (blank(f.options[i])) return r.fail("options[" + std::to_string(i) + "]", "expected a non-empty option");
        for (size_t k = 0; k < i; ++k)
          if (f.options[k] == f.options[i])
            return r.fail("options[" + std::to_string(i) + "]", "option \"" + printable(f.options[i].substr(0, 80)) + "\" repeats");
      }
    } else if (kind == "text") {
      f.kind = FieldKind::text;
    } else {
      return r.fail("kind", "expected \"text\", \"number\" or \"choice\"");
    }
    for (const char* k : {"min", "max"})
      if (f.kind != FieldKind::number && r.has(k)) return r.fail(k, "only for kind \"number\"");
    if (f.kind != FieldKind::choice && r.has("options")) return r.fail("options", "only for kind \"choice\"");
    fields.push_back(std::move(f));
  });
  if (!config.failed()) out = std::move(fields);
}

nlohmann::json to_json(const std::vector<DemographicField>& fields) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : fields) {
    nlohmann::json j = {{"name", f.name}, {"label", f.label}, {"kind", to_string(f.kind)}, {"required", f.required}};
    if (f.kind == FieldKind::number) {
      if (std::isfinite(f.min)) j["min"] = f.min;
      if (std::isfinite(f.max)) j["max"] = f.max;
    }
    if (f.kind == FieldKind::choice) j["options"] = f.options;
    a.push_back(j);
  }
  return a;
}

std::string check_demographic_field(const DemographicField& f, const nlohmann::json& v) {
  if (no_answer(v)) return f.required ? "required: no answer given" : "";
  switch (f.kind) {
    case FieldKind::text:
      if (!v.is_string()) return "expected text (a string), found " + json_type_name(v);
      if (v.get_ref<const std::string&>().size() > kMaxTextAnswer)
        return "expected at most " + std::to_string(kMaxTextAnswer) + " bytes of text";
      return "";
    case FieldKind::number: {
      if (!v.is_number()) return "expected a number, found " + json_type_name(v);
      const double x = v.get<double>();
      if (!std::isfinite(x) || x < f.min || x > f.max)
        return "expected a number in [" + short_number(f.min) + ", " + short_number(f.max) + "], found " +
               json_type_name(v);
      return "";
    }
    case FieldKind::choice:
      if (!v.is_string() || std::find(f.options.begin(), f.options.end(), v.get<std::string>()) == f.options.end())
        return "expected one of " + quoted_list(f.options) + ", found " + json_type_name(v);
      return "";
  }
  return "";
}

std::vector<FieldProblem> check_demographics(const nlohmann::json& answers, const std::vector<DemographicField>& fields) {
  if (!answers.is_object())
    return {{"", "expected a JSON object of answers (field: value), found " + json_type_name(answers)}};
  std::vector<FieldProblem> out;
  for (const auto& f : fields) {
    auto it = answers.find(f.name);
    const std::string m = check_demographic_field(f, it == answers.end() ? nlohmann::json(nullptr) : *it);
    if (!m.empty()) out.push_back({f.name, m});
  }
  std::vector<std::string> names;
  for (const auto& f : fields) names.push_back(f.name);
  for (auto it = answers.begin(); it != answers.end(); ++it)
    if (std::find(names.begin(), names.end(), it.key()) == names.end())
      out.push_back({it.key(), names.empty() ? "unknown field (the study asks no demographics)"
                                             : "unknown field (the study asks " + quoted_list(names) + ")"});
  return out;
}

std::string demographics_json(const nlohmann::json& answers, const std::vector<DemographicField>& fields) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (const auto& f : fields) {
    auto it = answers.is_object() ? answers.find(f.name) : answers.end();
    if (it == answers.end() || no_answer(*it)) o[f.name] = nullptr;
    else o[f.name] = nlohmann::ordered_json::parse(it->dump());
  }
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

Result<std::string> validated_demographics(const nlohmann::json& answers, const std::vector<DemographicField>& fields,
                                           const std::string& file, const std::string& prefix) {
  const auto problems = check_demographics(answers, fields);
  if (!problems.empty()) {
    const FieldProblem& p = problems.front();
    const std::string key = p.field.empty() ? (prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1))
                                            : prefix + printable(p.field.substr(0, 80));
    return InputError{file, key.empty() ? "" : "key " + key, p.message};
  }
  return demographics_json(answers, fields);
}

Result<std::string> load_demographics(const std::string& path, const std::vector<DemographicField>& fields) {
  auto j = read_json_file(path, "demographics file", size_t(1) << 20);
  if (!j) return j.error();
  return validated_demographics(*j, fields, path);
}

}  // namespace plm::experiment
