#include "experiment/study_config.h"

#include <filesystem>
#include <fstream>
#include <tuple>

#include "experiment/screen_text.h"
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
  read_demographic_fields(f, "demographics", c.demographics);
  read_counterbalancing(f, "counterbalancing", c.counterbalancing);
  f.boolean("session_csv", c.session_csv);
  f.object("texts", [&](JsonObjectReader& t) {
    t.string("instructions", c.texts.instructions);
    t.string("fixation", c.texts.fixation);
    t.string("pause", c.texts.pause);
    t.string("end", c.texts.end);
    t.string("form", c.texts.form);
    t.string("form_submit", c.texts.form_submit);
    t.string("practice", c.texts.practice);
    t.string("break", c.texts.break_text);
    // A file name, or null for none.
    for (auto [key, out] : {std::pair{"instructions_file", &c.texts.instructions_file},
                            std::pair{"practice_file", &c.texts.practice_file},
                            std::pair{"break_file", &c.texts.break_file}, std::pair{"end_file", &c.texts.end_file}}) {
      if (const auto* v = t.value(key); v && !v->is_null()) {
        if (!v->is_string() || v->get<std::string>().empty()) t.fail(key, "expected a file name or null");
        else *out = v->get<std::string>();
      }
    }
  });
  f.object("colours", [&](JsonObjectReader& t) {
    t.rgb("background", c.colours.background);
    t.rgb("selection", c.colours.selection);
    t.rgb("text", c.colours.text);
    t.rgb("floor", c.colours.floor);
    t.rgb("wood", c.colours.wood);
    t.rgb("error", c.colours.error);
  });
  f.object("camera", [&](JsonObjectReader& t) {
    t.number("distance_m", c.camera.distance_m, 0.1, 100);
    t.number("height_m", c.camera.height_m, -10, 100);
    t.number("target_height_m", c.camera.target_height_m, -10, 100);
    t.number("fov_deg", c.camera.fov_deg, 1, 170);
    t.number("yaw_deg", c.camera.yaw_deg, -360, 360);
  });
  f.object("viewing", [&](JsonObjectReader& t) { read_viewing_config(t, c.viewing); });
  f.object("check", [&](JsonObjectReader& t) { read_check_config(t, c.check); });
  f.integer("window_width", c.window_width, 64, 16384);
  f.integer("window_height", c.window_height, 64, 16384);
  f.integer("break_every_trials", c.break_every_trials, 0, 100000);
  f.number("end_screen_s", c.end_screen_s, 0, 86400);
  // The online settings, read by plm-serve (serve/online_config.h): one study file for lab and browser.
  f.ignore("online");
  if (auto e = f.finish()) return *e;
  return c;
}

Result<StudyConfig> load_study_config(const std::string& path) {
  auto j = read_json_file(path, "study configuration");
  if (!j) return j.error();
  auto c = study_config_from_json(*j, path);
  if (!c) return c;
  // The screen texts from files, relative to this file's folder.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  for (auto [key, file, text] :
       {std::tuple{"instructions_file", &c->texts.instructions_file, &c->texts.instructions},
        std::tuple{"practice_file", &c->texts.practice_file, &c->texts.practice},
        std::tuple{"break_file", &c->texts.break_file, &c->texts.break_text},
        std::tuple{"end_file", &c->texts.end_file, &c->texts.end}}) {
    if (file->empty()) continue;
    const std::filesystem::path p(*file);
    const std::string resolved = p.is_absolute() ? p.string() : (folder / p).lexically_normal().string();
    auto t = read_screen_text(resolved);
    if (!t) {
      InputError e = t.error();
      e.message += " (texts." + std::string(key) + " of " + path + ")";
      return e;
    }
    *text = std::move(*t);
  }
  return c;
}

nlohmann::json to_json(const StudyConfig& c) {
  nlohmann::json j;
  j["trials"] = c.trials;
  j["time_limit_s"] = c.time_limit_s;
  j["fixation_s"] = c.fixation_s;
  j["practice_trials"] = c.practice_trials;
  j["design"] = c.design;
  j["seed"] = c.seed ? nlohmann::json(*c.seed) : nlohmann::json(nullptr);
  j["demographics"] = to_json(c.demographics);
  j["counterbalancing"] = to_json(c.counterbalancing);
  j["session_csv"] = c.session_csv;
  j["texts"] = {{"instructions", c.texts.instructions},
                {"fixation", c.texts.fixation},
                {"pause", c.texts.pause},
                {"end", c.texts.end},
                {"form", c.texts.form},
                {"form_submit", c.texts.form_submit},
                {"practice", c.texts.practice},
                {"break", c.texts.break_text}};
  auto file_or_null = [](const std::string& f) { return f.empty() ? nlohmann::json(nullptr) : nlohmann::json(f); };
  j["texts"]["instructions_file"] = file_or_null(c.texts.instructions_file);
  j["texts"]["practice_file"] = file_or_null(c.texts.practice_file);
  j["texts"]["break_file"] = file_or_null(c.texts.break_file);
  j["texts"]["end_file"] = file_or_null(c.texts.end_file);
  j["colours"] = {{"background", c.colours.background},
                  {"selection", c.colours.selection},
                  {"text", c.colours.text},
                  {"floor", c.colours.floor},
                  {"wood", c.colours.wood},
                  {"error", c.colours.error}};
  j["camera"] = {{"distance_m", c.camera.distance_m},
                 {"height_m", c.camera.height_m},
                 {"target_height_m", c.camera.target_height_m},
                 {"fov_deg", c.camera.fov_deg},
                 {"yaw_deg", c.camera.yaw_deg}};
  j["viewing"] = to_json(c.viewing);
  j["check"] = to_json(c.check);
  j["window_width"] = c.window_width;
  j["window_height"] = c.window_height;
  j["break_every_trials"] = c.break_every_trials;
  j["end_screen_s"] = c.end_screen_s;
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
