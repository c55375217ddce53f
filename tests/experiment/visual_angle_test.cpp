// Degrees of visual angle to pixels (experiment/visual_angle.h): the exact
// formulas, the grid's geometry, where the physical size comes from, and the
// configuration keys.
#include "experiment/visual_angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "experiment/study_config.h"

using namespace plm::experiment;

namespace {
double deg(double r) { return r * 180 / std::numbers::pi; }
}  // namespace

TEST(VisualAngle, CentredSizeIsTheExactAtanFormulaNotTheSmallAngleOne) {
  // 10 degrees at 57 cm: 2·57·tan(5°) = 9.9737 cm (the small angle would say 9.948).
  EXPECT_NEAR(centred_size_cm(10, 57), 2 * 57 * std::tan(5 * std::numbers::pi / 180), 1e-12);
  EXPECT_NEAR(centred_size_cm(10, 57), 9.9737, 1e-4);
  EXPECT_GT(std::abs(centred_size_cm(10, 57) - 57 * 10 * std::numbers::pi / 180), 0.02);
  // The angle of two screen points, both ways round.
  EXPECT_NEAR(angle_between_deg(0, -5, 0, 5, 57), deg(2 * std::atan(5.0 / 57)), 1e-10);
  EXPECT_NEAR(angle_between_deg(0, 0, 1e-6, 0, 57), deg(1e-6 / 57), 1e-12);  // exact near 0 too
  EXPECT_NEAR(angle_between_deg(-3, 2, 4, -1, 40), angle_between_deg(4, -1, -3, 2, 40), 1e-12);
}

TEST(VisualAngle, GridSpacingAndWalkerHeightSubtendTheRequestedAnglesAtTheirPlaces) {
  ViewingConfig v;
  v.distance_cm = 60;
  v.screen_width_cm = 52;
  v.walker_height_deg = 8;
  v.grid_spacing_deg = 12;
  MonitorSize m;
  m.width_px = 1920, m.height_px = 1080;
  const ScreenGeometry g = resolve_screen_geometry(v, m);
  ASSERT_TRUE(g.known);
  EXPECT_EQ(g.width_source, "config");
  EXPECT_NEAR(g.px_per_cm, 1920 / 52.0, 1e-12);
  const DegreeLayout L = degree_layout(v, g, 1920, 1080);
  const double a = L.offset_cm;
  // Horizontal and vertical neighbours' centres 12 degrees apart, exactly.
  EXPECT_NEAR(angle_between_deg(-a, a, a, a, 60), 12, 1e-9);
  EXPECT_NEAR(angle_between_deg(a, a, a, -a, 60), 12, 1e-9);
  // The walker's screen segment at its place subtends 8 degrees; it is a
  // little longer than the centred 2·d·tan(4°), being off the line of sight.
  const double h = L.walker_height_cm;
  EXPECT_NEAR(angle_between_deg(a, a - h / 2, a, a + h / 2, 60), 8, 1e-9);
  EXPECT_GT(h, centred_size_cm(8, 60));
  EXPECT_LT(h, 1.05 * centred_size_cm(8, 60));
  EXPECT_NEAR(L.walker_height_px, h * 1920 / 52.0, 1e-9);
  EXPECT_NEAR(L.px_per_deg, 1920 / 52.0 * 2 * 60 * std::tan(0.5 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(L.screen_width_deg, deg(2 * std::atan(26.0 / 60)), 1e-9);
  // Centres in framebuffer pixels (origin bottom left): top left is up and left.
  EXPECT_NEAR(L.centres[0][0], 960 - a * g.px_per_cm, 1e-9);
  EXPECT_NEAR(L.centres[0][1], 540 + a * g.px_per_cm, 1e-9);
  EXPECT_NEAR(L.centres[3][0], 960 + a * g.px_per_cm, 1e-9);
  EXPECT_TRUE(L.fits);
  // A grid too big for a small window is reported as not fitting.
  EXPECT_FALSE(degree_layout(v, g, 640, 360).fits);
  EXPECT_NE(layout_warning(v, g, 640, 360).find("does not fit"), std::string::npos);
  EXPECT_EQ(layout_warning(v, g, 1920, 1080), "");
}

TEST(VisualAngle, PhysicalSizeFromTheConfigOrTheMonitorElsePixelsOnly) {
  MonitorSize m;
  m.width_px = 2560, m.height_px = 1440, m.width_mm = 597, m.height_mm = 336;
  ViewingConfig v;
  EXPECT_FALSE(resolve_screen_geometry(v, m).known);  // the default: pixels only
  EXPECT_NE(pixels_only_warning(resolve_screen_geometry(v, m)).find("viewing.distance_cm"), std::string::npos);
  v.distance_cm = 70;
  auto g = resolve_screen_geometry(v, m);
  EXPECT_FALSE(g.known);
  EXPECT_NE(g.unknown_reason.find("screen_width_cm"), std::string::npos);
  v.use_monitor_size = true;
  g = resolve_screen_geometry(v, m, 2.0);  // HiDPI: two framebuffer pixels per screen pixel
  ASSERT_TRUE(g.known);
  EXPECT_EQ(g.width_source, "monitor");
  EXPECT_NEAR(g.width_cm, 59.7, 1e-12);
  EXPECT_NEAR(g.px_per_cm, 2 * 2560 / 59.7, 1e-9);
  m.width_mm = 0;  // a monitor that reports nothing
  EXPECT_FALSE(resolve_screen_geometry(v, m).known);
  v.screen_width_cm = 60;  // the configured width wins
  g = resolve_screen_geometry(v, m);
  EXPECT_TRUE(g.known);
  EXPECT_EQ(g.width_source, "config");
  const auto j = stimulus_size_json(v, m, g, 2560, 1440, 0);
  EXPECT_EQ(j["units"], "degrees");
  EXPECT_EQ(j["viewing_distance_cm"], 70.0);
  EXPECT_EQ(j["screen_width_source"], "config");
  EXPECT_GT(j["px_per_deg"].get<double>(), 0);
  ViewingConfig none;
  const auto p = stimulus_size_json(none, m, resolve_screen_geometry(none, m), 2560, 1440, 412.5);
  EXPECT_EQ(p["units"], "pixels");
  EXPECT_EQ(p["walker_height_px"], 412.5);
}

TEST(VisualAngle, ConfigurationKeysRoundTripAndErrorsNameTheKey) {
  StudyConfig c;
  c.viewing.distance_cm = 57;
  c.viewing.screen_width_cm = 53.1;
  c.viewing.walker_height_deg = 7.5;
  c.check.duration_s = 0.5;
  c.check.max_frame_time_ms = 12;
  auto back = study_config_from_json(to_json(c), "x");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(*back->viewing.distance_cm, 57);
  EXPECT_EQ(*back->viewing.screen_width_cm, 53.1);
  EXPECT_EQ(back->viewing.walker_height_deg, 7.5);
  EXPECT_EQ(back->check.duration_s, 0.5);
  EXPECT_EQ(*back->check.max_frame_time_ms, 12);
  // Defaults: no physical size (pixels only), null frame-time limit (one refresh period).
  const auto d = to_json(StudyConfig{});
  EXPECT_TRUE(d["viewing"]["distance_cm"].is_null());
  EXPECT_TRUE(d["viewing"]["screen_width_cm"].is_null());
  EXPECT_TRUE(d["check"]["max_frame_time_ms"].is_null());
  EXPECT_EQ(d["check"]["duration_s"], 2.0);
  auto err = [](const char* text) {
    auto r = study_config_from_json(nlohmann::json::parse(text), "study.json");
    return r.ok() ? std::string("ok") : r.error().to_string();
  };
  EXPECT_EQ(err(R"({"viewing": {"distance_cm": "57"}})"),
            "study.json:key viewing.distance_cm: expected a number or null, found the string \"57\"");
  EXPECT_EQ(err(R"({"viewing": {"distance_cm": 0}})"),
            "study.json:key viewing.distance_cm: expected a number in [1, 100000] or null");
  EXPECT_EQ(err(R"({"viewing": {"distance": 57}})"), "study.json:key viewing.distance: unknown key");
  EXPECT_EQ(err(R"({"check": {"refresh_tolerance": 2}})"),
            "study.json:key check.refresh_tolerance: expected a number in [0, 1]");
  EXPECT_EQ(err(R"({"viewing": {"distance_cm": null}, "check": {"max_frame_time_ms": null}})"), "ok");
}
