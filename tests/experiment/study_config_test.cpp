// Study configuration files: defaults, round trip, errors naming the key.
#include "experiment/study_config.h"

#include <gtest/gtest.h>

using namespace plm::experiment;

namespace {
std::string err(const std::string& text) {
  auto r = study_config_from_json(nlohmann::json::parse(text), "study.json");
  return r.ok() ? "ok" : r.error().to_string();
}
}  // namespace

TEST(StudyConfig, DefaultsAreThePapers) {
  StudyConfig c;
  EXPECT_EQ(c.trials, 63);
  EXPECT_DOUBLE_EQ(c.time_limit_s, 10);
  EXPECT_DOUBLE_EQ(c.fixation_s, 1);
  EXPECT_EQ(c.design, "random");
  EXPECT_EQ(format_fixation(c.texts.fixation, 12), "12 trials remaining");
}

TEST(StudyConfig, RoundTripThroughJson) {
  StudyConfig c;
  c.trials = 20;
  c.seed = 99;
  c.design = "balanced";
  c.colours.wood = {0.5f, 0.25f, 0.125f};
  c.camera.yaw_deg = 45;
  c.texts.end = "Danke";
  auto back = study_config_from_json(to_json(c), "x");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(to_json(*back), to_json(c));
  EXPECT_EQ(*back->seed, 99);
  EXPECT_EQ(back->colours.wood[1], 0.25f);
  EXPECT_EQ(back->texts.end, "Danke");
}

TEST(StudyConfig, ErrorsNameTheKey) {
  EXPECT_EQ(err("{}"), "ok");
  EXPECT_EQ(err(R"({"time_limit_s": "10"})"), "study.json:key time_limit_s: expected a number, found the string \"10\"");
  EXPECT_EQ(err(R"({"trials": 6.5})"), "study.json:key trials: expected an integer, found 6.5");
  EXPECT_EQ(err(R"({"trials": 0})"), "study.json:key trials: expected an integer in [1, 100000]");
  EXPECT_EQ(err(R"({"design": "latin"})"), "study.json:key design: expected \"random\" or \"balanced\"");
  EXPECT_EQ(err(R"({"camera": {"fov": 40}})"), "study.json:key camera.fov: unknown key");
  EXPECT_EQ(err(R"({"colours": {"wood": [1, 2, 3]}})"), "study.json:key colours.wood: expected [r, g, b] with values in [0, 1]");
  EXPECT_EQ(err(R"({"texts": {"pause": 3}})"), "study.json:key texts.pause: expected a string, found 3");
  EXPECT_EQ(err(R"({"colors": {}})"), "study.json:key colors: unknown key");
}

TEST(StudyConfig, FileErrors) {
  auto missing = load_study_config("/nonexistent/plm/study.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "no such study configuration");
}
