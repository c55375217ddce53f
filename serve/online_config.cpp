#include "serve/online_config.h"

#include "stimuli/json_reader.h"

namespace plm::serve {
namespace {

// URL parameter names are plain identifiers (they go into a URL and the page's code).
bool is_param_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

bool is_http_url(const std::string& s) {
  return s.rfind("https://", 0) == 0 || s.rfind("http://", 0) == 0;
}

}  // namespace

Result<OnlineConfig> online_config_from_json(const nlohmann::json& study, const std::string& file) {
  OnlineConfig c;
  if (!study.is_object() || !study.contains("online")) return c;
  // Strict: a typo in an online key must not be ignored (the lab keys are read by load_study_config).
  JsonObjectReader o(study["online"], file, "online.");
  for (auto [key, out] : {std::pair{"participant_param", &c.participant_param},
                          std::pair{"study_param", &c.study_param}, std::pair{"session_param", &c.session_param}}) {
    o.string(key, *out);
    if (!o.failed() && !is_param_name(*out)) o.fail(key, "expected a URL parameter name (letters, digits, _ or -)");
  }
  o.string("completion_code", c.completion_code);
  o.string("completion_url", c.completion_url);
  if (!o.failed() && !c.completion_url.empty() && !is_http_url(c.completion_url))
    o.fail("completion_url", "expected an http(s) URL");
  o.string("consent", c.consent);
  o.integer("min_screen_width_px", c.min_screen_width_px, 0, 100000);
  o.integer("min_screen_height_px", c.min_screen_height_px, 0, 100000);
  if (auto e = o.finish()) return *e;
  return c;
}

Result<OnlineConfig> load_online_config(const std::string& path) {
  auto j = read_json_file(path, "study configuration");
  if (!j) return j.error();
  return online_config_from_json(*j, path);
}

nlohmann::json public_study_json(const OnlineConfig& o, double time_limit_s, int trials) {
  return {{"participant_param", o.participant_param},
          {"study_param", o.study_param},
          {"session_param", o.session_param},
          {"consent", o.consent},
          {"min_screen_width_px", o.min_screen_width_px},
          {"min_screen_height_px", o.min_screen_height_px},
          {"time_limit_s", time_limit_s},
          {"trials", trials}};
}

}  // namespace plm::serve
