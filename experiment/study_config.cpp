#include "experiment/study_config.h"

#include <filesystem>
#include <fstream>

#include "stimuli/json_reader.h"

namespace plm::experiment {

Result<StudyConfig> study_config_from_json(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) return InputError{file, "", "expected a JSON object"};
  StudyConfig c;
  JsonObjectReader f(j, file);
  f.integer("trials", c.trials, 1, 100000);
  f.number("time_limit_s", c.time_limit_s, 0.1, 86400);
  f.number("fixation_s", c.fixation_s, 0, 3600);
  f.integer("practice_trials", c.practice_trials, 0, 10000);
  f.string("design", c.design);
  if (c.design != "random" && c.design != "balanced") f.fail("design", "expected \"random\" or \"balanced\"");
  f.integer64("seed", c.seed);
  f.object("texts", [&](JsonObjectReader& t) {
    t.string("instructions", c.texts.instructions);
    t.string("fixation", c.texts.fixation);
    t.string("pause", c.texts.pause);
    t.string("end", c.texts.end);
  });
  f.object("colours", [&](JsonObjectReader& t) {
    t.rgb("background", c.colours.background);
    t.rgb("selection", c.colours.selection);
    t.rgb("text", c.colours.text);
    t.rgb("floor", c.colours.floor);
    t.rgb("wood", c.colours.wood);
  });
  f.object("camera", [&](JsonObjectReader& t) {
    t.number("distance_m", c.camera.distance_m, 0.1, 100);
    t.number("height_m", c.camera.height_m, -10, 100);
    t.number("target_height_m", c.camera.target_height_m, -10, 100);
    t.number("fov_deg", c.camera.fov_deg, 1, 170);
    t.number("yaw_deg", c.camera.yaw_deg, -360, 360);
  });
  f.integer("window_width", c.window_width, 64, 16384);
  f.integer("window_height", c.window_height, 64, 16384);
  if (auto e = f.finish()) return *e;
  return c;
}

Result<StudyConfig> load_study_config(const std::string& path) {
  auto j = read_json_file(path, "study configuration");
  if (!j) return j.error();
  return study_config_from_json(*j, path);
}

nlohmann::json to_json(const StudyConfig& c) {
  nlohmann::json j;
  j["trials"] = c.trials;
  j["time_limit_s"] = c.time_limit_s;
  j["fixation_s"] = c.fixation_s;
  j["practice_trials"] = c.practice_trials;
  j["design"] = c.design;
  j["seed"] = c.seed ? nlohmann::json(*c.seed) : nlohmann::json(nullptr);
  j["texts"] = {{"instructions", c.texts.instructions},
                {"fixation", c.texts.fixation},
                {"pause", c.texts.pause},
                {"end", c.texts.end}};
  j["colours"] = {{"background", c.colours.background},
                  {"selection", c.colours.selection},
                  {"text", c.colours.text},
                  {"floor", c.colours.floor},
                  {"wood", c.colours.wood}};
  j["camera"] = {{"distance_m", c.camera.distance_m},
                 {"height_m", c.camera.height_m},
                 {"target_height_m", c.camera.target_height_m},
                 {"fov_deg", c.camera.fov_deg},
                 {"yaw_deg", c.camera.yaw_deg}};
  j["window_width"] = c.window_width;
  j["window_height"] = c.window_height;
  return j;
}

Status write_study_config(const StudyConfig& c, const std::string& path, bool overwrite) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) return InputError{path, "", "file already exists"};
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return InputError{path, "", "cannot write file"};
  out << to_json(c).dump(2) << "\n";
  if (!out) return InputError{path, "", "cannot write file"};
  return Ok{};
}

std::string format_fixation(const std::string& text, int remaining) {
  std::string out = text;
  const std::string key = "{remaining}";
  for (size_t p = out.find(key); p != std::string::npos; p = out.find(key, p))
    out.replace(p, key.size(), std::to_string(remaining)), p += std::to_string(remaining).size();
  return out;
}

}  // namespace plm::experiment
