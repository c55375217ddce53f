// The windowed front end in a real window (run under xvfb-run with Mesa's
// software OpenGL): a simulated observer clicks through a short study through
// the same input path as the mouse; the screenshots of the first trial frame
// and of the fixation screen are checked from their pixels.
#include "experiment/gl/window_frontend.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "experiment/session_log.h"
#include "experiment/trial_plan.h"
#include "stimuli/procedural_walker.h"

#include "png_image.h"

using namespace plm::experiment;
using plm_test::Image;
using plm_test::load_png;

namespace {

bool have_display() { return std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr; }

// Pixels in [x0, x1) x [y0, y1) (fractions of the image) whose colour differs
// from `bg` (0..1) by more than 12/255 in some channel.
int count_differing(const Image& im, double x0, double x1, double y0, double y1, const Rgb& bg) {
  int n = 0;
  for (int y = int(y0 * im.h); y < int(y1 * im.h); ++y)
    for (int x = int(x0 * im.w); x < int(x1 * im.w); ++x) {
      const unsigned char* c = im.at(x, y);
      for (int k = 0; k < 3; ++k)
        if (std::abs(int(c[k]) - int(std::lround(bg[size_t(k)] * 255))) > 12) {
          ++n;
          break;
        }
    }
  return n;
}

struct Study {
  StudyConfig config;
  plm::StimulusSet set;
  MemoryLog log;
  std::unique_ptr<TrialScheduler> scheduler;
  std::unique_ptr<SimulatedObserver> observer;
  std::unique_ptr<ObserverResponder> responder;

  explicit Study(int trials) {
    config.trials = trials;
    config.time_limit_s = 10;
    config.fixation_s = 0.3;
    set = *plm::builtin_stimulus_set("default21");
    auto plan = make_study_plan(config, set.ids(), 5);
    scheduler = std::make_unique<TrialScheduler>(config, *plan, log);
    ObserverConfig oc;
    oc.rt_log_mean = std::log(0.7);  // quick answers keep the test short
    oc.rt_log_sd = 0.2;
    oc.timeout_rate = 0;
    oc.seed = 3;
    observer = std::make_unique<SimulatedObserver>(*SimulatedObserver::create(oc, set, 1));
    responder = std::make_unique<ObserverResponder>(*observer);
  }
};

}  // namespace

TEST(GlWindow, SimulatedObserverClicksThroughStudyAndScreenshotsShowMannequinsAndText) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  Study st(3);
  const std::string dir = std::string(PLM_BINARY_DIR) + "/gl_window_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WindowOptions wo;
  wo.width = 960, wo.height = 540;
  wo.screenshot_dir = dir;
  DisplayInfo shown;
  int display_calls = 0;
  std::atomic<bool> stop{false};
  auto rc = run_windowed_session(wo, st.set, st.config, *st.scheduler, st.responder.get(),
                                 [&](const DisplayInfo& d) { shown = d, ++display_calls; }, stop);
  ASSERT_TRUE(rc.ok()) << rc.error().to_string();
  EXPECT_EQ(*rc, 0);

  // The display was reported once, before the first trial, with a real GL context.
  EXPECT_EQ(display_calls, 1);
  EXPECT_FALSE(shown.gl_renderer.empty());
  EXPECT_EQ(shown.width, 960);
  EXPECT_EQ(shown.height, 540);
  EXPECT_GT(shown.refresh_hz, 10);

  // Three answered trials, by simulated clicks, each on two distinct walkers shown.
  EXPECT_EQ(st.scheduler->final_status(), plm::schema::SessionStatus::completed);
  int answered = 0;
  for (const auto& a : st.log.attempts) {
    if (a.outcome != plm::schema::Outcome::answered) continue;
    ++answered;
    EXPECT_EQ(a.input_method, "simulated");
    EXPECT_NE(a.chosen_1, a.chosen_2);
    EXPECT_NE(std::find(a.walkers.begin(), a.walkers.end(), a.chosen_1), a.walkers.end());
    EXPECT_NE(std::find(a.walkers.begin(), a.walkers.end(), a.chosen_2), a.walkers.end());
    ASSERT_TRUE(a.second_click_s.has_value());
    EXPECT_GT(*a.second_click_s, 0.0);
    EXPECT_GT(a.frames_drawn, 5);
  }
  EXPECT_EQ(answered, 3);

  // The first trial frame: every quadrant holds a mannequin (a good share of
  // its pixels differ from the background), while the quadrants' outer
  // corners stay background.
  const Rgb bg = st.config.colours.background;
  const Image trial = load_png(dir + "/trial.png");
  ASSERT_EQ(trial.w, 960) << "no trial screenshot";
  ASSERT_EQ(trial.h, 540);
  const double quad_area = 480.0 * 270.0;
  for (int q = 0; q < 4; ++q) {
    const double x0 = (q % 2) * 0.5, y0 = (q / 2) * 0.5;
    const int figure = count_differing(trial, x0, x0 + 0.5, y0, y0 + 0.5, bg);
    EXPECT_GT(figure, 0.03 * quad_area) << "quadrant " << q << " shows no mannequin";
    const int corner = count_differing(trial, x0, x0 + 0.1, y0, y0 + 0.1, bg);
    EXPECT_LT(corner, 0.01 * (0.1 * 960) * (0.1 * 540)) << "quadrant " << q << " corner is not background";
  }

  // The fixation screen: text (the number of trials remaining) in the centre,
  // nothing near the edges.
  const Image fix = load_png(dir + "/fixation.png");
  ASSERT_EQ(fix.w, 960) << "no fixation screenshot";
  EXPECT_GT(count_differing(fix, 0.3, 0.7, 0.4, 0.6, bg), 200);
  EXPECT_EQ(count_differing(fix, 0.0, 1.0, 0.0, 0.3, bg), 0);
  EXPECT_EQ(count_differing(fix, 0.0, 1.0, 0.7, 1.0, bg), 0);
  // ... and it is text, not a filled block: the centre is mostly background.
  EXPECT_LT(count_differing(fix, 0.3, 0.7, 0.4, 0.6, bg), 0.5 * (0.4 * 960) * (0.2 * 540));
}

// The render thread draws on its own X connection; the GLFW-context fallback
// (forced here as PLM_RENDER_CONNECTION=shared does) runs a study just as well.
TEST(GlWindow, BothRenderContextsRunAStudy) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  for (const char* choice : {"", "shared"}) {
    if (*choice) setenv("PLM_RENDER_CONNECTION", choice, 1);
    Study st(2);
    WindowOptions wo;
    wo.width = 640, wo.height = 360;
    std::atomic<bool> stop{false};
    DisplayInfo shown;
    auto rc = run_windowed_session(wo, st.set, st.config, *st.scheduler, st.responder.get(),
                                   [&](const DisplayInfo& d) { shown = d; }, stop);
    unsetenv("PLM_RENDER_CONNECTION");
    ASSERT_TRUE(rc.ok()) << rc.error().to_string();
    EXPECT_EQ(shown.render_context, *choice ? "GLFW context" : "own X connection");
    EXPECT_EQ(st.scheduler->final_status(), plm::schema::SessionStatus::completed);
    for (const auto& a : st.log.attempts) EXPECT_GT(a.frames_drawn, 5);
  }
}

TEST(GlWindow, StopRequestAbortsTheSession) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  Study st(3);
  WindowOptions wo;
  wo.width = 640, wo.height = 360;
  std::atomic<bool> stop{false};
  // No observer: nobody answers; a signal arrives during the instructions.
  auto rc = run_windowed_session(wo, st.set, st.config, *st.scheduler, nullptr,
                                 [&](const DisplayInfo&) { stop = true; }, stop);
  ASSERT_TRUE(rc.ok()) << rc.error().to_string();
  EXPECT_TRUE(st.scheduler->finished());
  EXPECT_EQ(st.scheduler->final_status(), plm::schema::SessionStatus::aborted);
}

TEST(GlWindow, PreviewAndBenchmarkRunAndUnknownWalkerIsAnError) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  StudyConfig config;
  const plm::StimulusSet set = *plm::builtin_stimulus_set("default21");
  WindowOptions wo;
  wo.width = 640, wo.height = 360;
  const std::string dir = std::string(PLM_BINARY_DIR) + "/gl_window_test";
  std::filesystem::create_directories(dir);
  wo.screenshot_dir = dir;
  auto s = run_preview(wo, set, config, {"M1", "F1", "M2", "F2", "M3"}, 3);
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  const Image pv = load_png(dir + "/preview.png");
  ASSERT_EQ(pv.w, 640);
  for (int q = 0; q < 4; ++q)
    EXPECT_GT(count_differing(pv, (q % 2) * 0.5, (q % 2) * 0.5 + 0.5, (q / 2) * 0.5, (q / 2) * 0.5 + 0.5,
                              config.colours.background),
              0.03 * 320 * 180);
  auto bad = run_preview(wo, set, config, {"M1", "nobody"}, 3);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().to_string().find("nobody"), std::string::npos);
  EXPECT_TRUE(run_frame_benchmark(wo, set, config, 5).ok());
  EXPECT_FALSE(run_frame_benchmark(wo, set, config, 0).ok());
}
