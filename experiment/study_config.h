#pragma once
// The study configuration: every number and text of a session, as a JSON file
// (`plm-experiment --write-config FILE` writes the defaults, docs/plm-experiment.md
// documents each key). Times in seconds, lengths in metres, angles in degrees
// (camera only, as labs think of field of view), colours RGB in [0, 1].
#include <array>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/counterbalance.h"
#include "experiment/demographics.h"
#include "experiment/system_check.h"
#include "experiment/visual_angle.h"
#include "stimuli/result.h"

namespace plm::experiment {

using Rgb = std::array<float, 3>;  // same as plm::Rgb of the renderer

struct StudyTexts {
  std::string instructions =
      "Four people are walking. Click the TWO that walk most alike.\n"
      "Click a walker again to undo. Keys 1-4 work too.\n\n"
      "Press any key or click to begin.";
  std::string fixation = "{remaining} trials remaining";  // "{remaining}" is replaced
  std::string pause = "Paused.  C or click: continue   Q: quit";
  std::string end = "Thank you! The session is complete.";  // the end (debrief) screen
  // Heading of the participant form (experiment/participant_form.h).
  std::string form = "# Before we begin\nPlease answer these questions. Fields marked * are required.";
  std::string form_submit = "Continue";  // the form's button
  // Shown after the instructions when the session has practice trials to do
  // ("" = no such screen); "{remaining}" is replaced by their number.
  std::string practice;
  // The break screen every break_every_trials; "{done}", "{total}", "{remaining}" are replaced.
  std::string break_text =
      "# Break\nYou have done {done} of {total} trials.\nRest your eyes for a moment.\n\n"
      "Press any key or click to go on.";
  // UTF-8 text files that replace instructions, practice, break and end when
  // given ("" = none; JSON null); relative to the configuration file's
  // folder. load_study_config reads them into the texts above, so a recorded
  // configuration holds the texts themselves.
  std::string instructions_file, practice_file, break_file, end_file;
};

struct StudyColours {
  Rgb background{0.55, 0.55, 0.55};
  Rgb selection{1.0, 0.75, 0.1};
  Rgb text{1.0, 1.0, 1.0};
  Rgb floor{0.42, 0.42, 0.42};
  Rgb wood{0.72, 0.53, 0.33};
  Rgb error{1.0, 0.62, 0.55};  // the participant form's problems beside a field
};

struct StudyCamera {
  double distance_m = 3.2;       // from the target, horizontally
  double height_m = 1.1;         // eye height
  double target_height_m = 0.9;  // point looked at, above the floor
  double fov_deg = 40.0;         // vertical field of view
  double yaw_deg = 30.0;         // 0 = walker seen from the front, 90 = from its left side
};

struct StudyConfig {
  int trials = 63;             // answered trials that count
  double time_limit_s = 10.0;  // per trial, from stimulus onset
  double fixation_s = 1.0;     // fixation screen between trials
  int practice_trials = 0;     // answered practice trials before the real ones
  std::string design = "random";  // "random" | "balanced"
  std::optional<long long> seed;  // session seed; random (and recorded) when absent
  StudyTexts texts;
  StudyColours colours;
  StudyCamera camera;
  // Stimulus size in degrees of visual angle (experiment/visual_angle.h); in
  // pixels only (the default layout) while no viewing distance and screen width are known.
  ViewingConfig viewing;
  // The pre-session check's durations and thresholds (experiment/system_check.h, --check).
  CheckConfig check;
  // The participant form's fields, stored in session.demographics (experiment/demographics.h).
  std::vector<DemographicField> demographics = default_demographic_fields();
  // Across participants: which plan each one gets (experiment/counterbalance.h).
  StudyCounterbalancing counterbalancing;
  bool session_csv = true;  // a completed session's tidy CSV beside its database (experiment/session_csv.h)
  int window_width = 1280, window_height = 720;
  int break_every_trials = 0;  // a break screen after every N answered real trials; 0 = none
  double end_screen_s = 10.0;  // the end (debrief) screen stays until a key or click, or this long
};

// Reads and validates a study file. Unknown keys, wrong types and out-of-range
// values are errors naming the key, e.g. "study.json:key time_limit_s: expected a number".
// The texts.*_file files are read too (relative paths against the file's
// folder); a missing or undecodable one is an error naming that file.
Result<StudyConfig> load_study_config(const std::string& path);
// The same from parsed JSON (`file` only names the source in errors).
Result<StudyConfig> study_config_from_json(const nlohmann::json& j, const std::string& file);
nlohmann::json to_json(const StudyConfig& c);
// Writes the configuration as pretty JSON; refuses to overwrite nothing silently:
// an existing file is replaced only when `overwrite`.
Status write_study_config(const StudyConfig& c, const std::string& path, bool overwrite = false);

// The fixation text with "{remaining}" replaced by `remaining`.
std::string format_fixation(const std::string& text, int remaining);

}  // namespace plm::experiment
