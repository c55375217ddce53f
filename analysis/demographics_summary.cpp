#include "analysis/demographics_summary.h"

#include <algorithm>

#include "plot/html.h"
#include "schema/tidy_trials.h"

namespace plm::analysis {
namespace {

using Answers = nlohmann::ordered_json;

std::string text_of(const Answers& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string number(double x) { return plot::fmt(x, "%g"); }

}  // namespace

Demographics study_demographics(const Study& study) {
  Demographics d;
  std::vector<const schema::SessionInfo*> infos;
  for (const SessionEntry& s : study.sessions) infos.push_back(&s.info);
  d.fields = schema::demographic_fields(infos);
  for (const SessionEntry& s : study.sessions) {
    if (s.info.demographics_json.empty() || d.answers.count(s.info.participant)) continue;
    Answers a = Answers::parse(s.info.demographics_json, nullptr, false);
    if (a.is_object()) d.answers.emplace(s.info.participant, std::move(a));
  }
  return d;
}

std::string demographic_cell(const Demographics& d, const std::string& participant, const std::string& field) {
  auto it = d.answers.find(participant);
  if (it == d.answers.end()) return "";
  auto v = it->second.find(field);
  return v == it->second.end() ? "" : text_of(*v);
}

nlohmann::json demographics_summary(const Demographics& d, const std::vector<std::string>& participants) {
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& f : d.fields) {
    std::vector<Answers> values;
    int missing = 0;
    for (const std::string& p : participants) {
      auto it = d.answers.find(p);
      const Answers* v = nullptr;
      if (it != d.answers.end()) {
        auto k = it->second.find(f);
        if (k != it->second.end() && !k->is_null()) v = &*k;
      }
      if (v) values.push_back(*v);
      else ++missing;
    }
    const bool numbers = !values.empty() && std::all_of(values.begin(), values.end(),
                                                        [](const Answers& v) { return v.is_number(); });
    nlohmann::json s = {{"n", values.size()}, {"missing", missing}};
    if (numbers) {
      std::vector<double> x;
      for (const auto& v : values) x.push_back(v.get<double>());
      std::sort(x.begin(), x.end());
      const size_t m = x.size() / 2;
      s["kind"] = "number";
      s["min"] = x.front();
      s["median"] = x.size() % 2 ? x[m] : 0.5 * (x[m - 1] + x[m]);
      s["max"] = x.back();
    } else {
      nlohmann::json counts = nlohmann::json::object();
      for (const auto& v : values) {
        const std::string key = text_of(v);
        counts[key] = counts.value(key, 0) + 1;
      }
      s["kind"] = "counts";
      s["counts"] = counts;
    }
    out[f] = s;
  }
  return out;
}

std::vector<std::string> demographics_lines(const nlohmann::json& summary, const std::vector<std::string>& fields) {
  std::vector<std::string> lines;
  for (const std::string& f : fields) {
    if (!summary.contains(f)) continue;
    const nlohmann::json& s = summary[f];
    std::string l = f + ": ";
    if (s.value("kind", "") == "number") {
      l += std::to_string(s["n"].get<int>()) + " answered, min " + number(s["min"].get<double>()) + ", median " +
           number(s["median"].get<double>()) + ", max " + number(s["max"].get<double>());
    } else {
      // Most frequent first.
      std::vector<std::pair<std::string, int>> c;
      for (auto it = s["counts"].begin(); it != s["counts"].end(); ++it) c.emplace_back(it.key(), it.value().get<int>());
      std::stable_sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
      for (size_t i = 0; i < c.size(); ++i) l += (i ? ", " : "") + c[i].first + " " + std::to_string(c[i].second);
      if (c.empty()) {
        lines.push_back(l + "no answers");
        continue;
      }
    }
    const int missing = s.value("missing", 0);
    if (missing > 0) l += "; " + std::to_string(missing) + " no answer";
    lines.push_back(l);
  }
  return lines;
}

}  // namespace plm::analysis
