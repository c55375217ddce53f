// Metric files: round trip, and clear errors for files that do not fit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "metric/features.h"
#include "metric/metric.h"
#include "synthetic_walkers.h"

namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("plm_metric_file_" + std::to_string(::getpid()) + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(MetricFile, RoundTripKeepsEveryFieldAndTheDistance) {
  plm::Metric m;
  m.calibration_c = 0.125;
  m.calibration_slope = 2.0;
  m.samples_per_cycle = 20;
  m.stimulus_set_hash = "abc";
  m.terms = {{plm::Component::angles, plm::Shaping::sigmoid, 1.0, 0.5, {1, 0, 2, 0, 0.5, 0, 0, 3, 0}},
             {plm::Component::velocities, plm::Shaping::power, 0.3, 1.0, {0, 0, 0, 0, 0, 1, 1, 1, 0}}};
  m.fit = R"({"rmse":0.1})";
  const std::string path = temp_file("rt.json", "");
  ASSERT_TRUE(m.save(path).ok());
  auto l = plm::Metric::load(path);
  ASSERT_TRUE(l.ok()) << l.error().to_string();
  EXPECT_EQ(l->terms.size(), 2u);
  EXPECT_EQ(l->terms[0].group_weights, m.terms[0].group_weights);
  EXPECT_EQ(l->groups.names, m.groups.names);
  EXPECT_EQ(l->stimulus_set_hash, "abc");
  EXPECT_EQ(l->fit, R"({"rmse":0.1})");
  EXPECT_DOUBLE_EQ(l->terms[1].n, 0.3);
  const plm::Walker a = plm::testing::synthetic_walker(0), b = plm::testing::synthetic_walker(1);
  EXPECT_DOUBLE_EQ(l->clip_distance(a, b), m.clip_distance(a, b));
  EXPECT_DOUBLE_EQ(l->calibration_c, 0.125);
  EXPECT_DOUBLE_EQ(l->calibration_slope, 2.0);
  // A metric: the calibration is not part of the distance.
  EXPECT_EQ(l->clip_distance(a, a), 0.0);
  EXPECT_GT(l->clip_distance(a, b), 0.0);
}

// Version 1 files kept c in the distance; they load with c as the calibration.
TEST(MetricFile, VersionOneCIsReadAsCalibration) {
  const std::string path = temp_file("v1.json", R"({"format":"plm-metric","version":1,"c":-0.5,
    "terms":[{"component":"angles","shaping":"manhattan","weights":{"head":0,"pelvis":0,"clavicle":0,"upperarm":0,
    "forearm":1,"hand":0,"thigh":0,"calf":0,"toe":0}}]})");
  auto l = plm::Metric::load(path);
  ASSERT_TRUE(l.ok()) << l.error().to_string();
  EXPECT_DOUBLE_EQ(l->calibration_c, -0.5);
  const plm::Walker a = plm::testing::synthetic_walker(0);
  EXPECT_EQ(l->clip_distance(a, a), 0.0);
}

TEST(MetricFile, ErrorsNameFileAndKey) {
  struct Case { const char* text; const char* key; };
  const Case cases[] = {
      {"[1,2]", ""},
      {R"({"format":"other","version":1})", "key format"},
      {R"({"format":"plm-metric","version":3})", "key version"},
      {R"({"format":"plm-metric","version":2,"calibration":{"c":"x"},"terms":[]})", "key calibration.c"},
      {R"({"format":"plm-metric","version":2,"calibration":[1],"terms":[]})", "key calibration"},
      {R"({"format":"plm-metric","version":1,"c":0,"terms":[]})", "key terms"},
      {R"({"format":"plm-metric","version":1,"c":0,"terms":[{"component":"speed","shaping":"squared","weights":{}}]})",
       "key terms[0].component"},
      {R"({"format":"plm-metric","version":1,"c":"x","terms":[]})", "key c"},
      {R"({"format":"plm-metric","version":1,"c":0,"groups":{"head":["head"]},"terms":[{"component":"angles","shaping":"squared","weights":{"head":-1}}]})",
       "key terms[0].weights.head"},
      {R"({"format":"plm-metric","version":1,"c":0,"groups":{"head":["head"]},"terms":[{"component":"angles","shaping":"squared","weights":{"head":1,"neck":2}}]})",
       "key terms[0].weights.neck"},
      {R"({"format":"plm-metric","version":1,"c":0,"terms":[{"component":"angles","shaping":"power","n":0,"weights":{}}]})",
       "key terms[0].n"},
      {R"({"format":"plm-metric","version":1,"skeleton":["a","b"],"c":0,"terms":[]})", "key groups"},
      // Wrong types are named, never an escaped nlohmann exception.
      {R"({"format":"plm-metric","version":1,"c":0,"terms":[{"component":"angles","shaping":5,"weights":{}}]})",
       "key terms[0].shaping: expected a string, found 5"},
      {R"({"format":"plm-metric","version":"2","terms":[]})", "key version: expected an integer, found the string \"2\""},
      {R"({"format":"plm-metric","version":2,"samples_per_cycle":1e300,"terms":[]})", "key samples_per_cycle"},
      {R"({"format":"plm-metric","version":2,"stimulus_set_hash":[],"terms":[]})", "key stimulus_set_hash"},
      {R"({"format":"plm-metric","version":1,"c":0,"terms":[7]})", "key terms[0]: expected a JSON object"},
      {"{not json", "line 1, column"},
  };
  for (const Case& c : cases) {
    const std::string p = temp_file("bad.json", c.text);
    auto m = plm::Metric::load(p);
    ASSERT_FALSE(m.ok()) << c.text;
    EXPECT_EQ(m.error().file, p);
    EXPECT_NE(m.error().to_string().find(c.key), std::string::npos) << m.error().to_string();
  }
  EXPECT_FALSE(plm::Metric::load("/nonexistent/metric.json").ok());
}

TEST(MetricFile, SkeletonMismatchIsReported) {
  plm::Metric m;
  m.skeleton_joints = {"root", "a"};
  plm::Skeleton s = plm::mannequin_skeleton();
  EXPECT_NE(m.skeleton_mismatch(s), "");
  EXPECT_EQ(plm::Metric{}.skeleton_mismatch(s), "");
}

}  // namespace
