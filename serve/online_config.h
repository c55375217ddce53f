#pragma once
// The online part of a study file: the `online` object beside the lab keys
// (plm-experiment ignores it, so one file serves both). Every key is optional;
// docs/plm-serve.md documents them.
//   "online": {"participant_param": "PROLIFIC_PID", "study_param": "STUDY_ID",
//              "session_param": "SESSION_ID", "completion_code": "C0DE",
//              "completion_url": "https://app.prolific.com/submissions/complete?cc=C0DE",
//              "consent": "# Consent\n...", "min_screen_width_px": 1024,
//              "min_screen_height_px": 700}
#include <string>

#include <nlohmann/json.hpp>

#include "stimuli/result.h"

namespace plm::serve {

struct OnlineConfig {
  // URL parameters of the study link that carry the ids (Prolific's names by default).
  std::string participant_param = "PROLIFIC_PID";
  std::string study_param = "STUDY_ID";
  std::string session_param = "SESSION_ID";
  std::string completion_code;  // shown on the end screen ("" = none)
  std::string completion_url;   // the end screen redirects here ("" = none); http(s) only
  std::string consent;          // consent page text (screen-text markup); "" = no consent page
  int min_screen_width_px = 800, min_screen_height_px = 600;  // smaller screens are refused before consent
};

// Reads the `online` object of a parsed study file (absent = defaults). Errors
// name the key, e.g. "study.json:key online.completion_url: expected an http(s) URL".
Result<OnlineConfig> online_config_from_json(const nlohmann::json& study, const std::string& file);
// Reads the study file's `online` object (the file is read again; load_study_config reads the rest).
Result<OnlineConfig> load_online_config(const std::string& path);

// What the browser may know of the study before a session exists (GET /api/v1/study).
nlohmann::json public_study_json(const OnlineConfig& online, double time_limit_s, int trials);

}  // namespace plm::serve
