// Stimulus size in degrees of visual angle, checked from the pixels (run
// under xvfb-run with Mesa's software OpenGL): with a viewing distance and a
// screen width configured, the preview's screenshot shows each walker
// subtending the requested angle at that distance, measured from the
// non-background pixels of one quadrant and the test's own geometry. A
// different distance gives a height outside the 2 % band (the negative control).
#include "experiment/gl/window_frontend.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>

#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"

#include "png_image.h"

using namespace plm::experiment;
using plm_test::Image;
using plm_test::load_png;

namespace {


bool have_display() { return std::getenv("DISPLAY") != nullptr; }

// The walker's pixels in one quadrant of the screenshot: the mannequin is
// painted red (wood colour (1, 0.1, 0.05)) on a grey background with the
// floor disc in the background's grey, so a pixel belongs to it when red
// clearly dominates (grey shadows and white labels do not).
struct Extent {
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
  long pixels = 0;
};
Extent walker_extent(const Image& im, int quadrant) {
  Extent e;
  const int qx = (quadrant % 2) * (im.w / 2), qy = (quadrant / 2) * (im.h / 2);
  for (int y = qy; y < qy + im.h / 2; ++y)
    for (int x = qx; x < qx + im.w / 2; ++x) {
      const unsigned char* c = im.at(x, y);
      if (c[0] > 60 && c[0] - std::max(c[1], c[2]) > 50) {
        e.x0 = std::min(e.x0, x), e.x1 = std::max(e.x1, x);
        e.y0 = std::min(e.y0, y), e.y1 = std::max(e.y1, y);
        ++e.pixels;
      }
    }
  return e;
}

// The angle, degrees, the eye at `d` cm in front of the window's centre sees
// between two window pixels' edges (x, y in pixels from the top left).
double angle_deg(double x0, double y0, double x1, double y1, double w, double h, double px_per_cm, double d) {
  const double ax = (x0 - w / 2) / px_per_cm, ay = (h / 2 - y0) / px_per_cm;
  const double bx = (x1 - w / 2) / px_per_cm, by = (h / 2 - y1) / px_per_cm;
  const double dot = ax * bx + ay * by + d * d;
  const double cx = ay * d - d * by, cy = d * bx - ax * d, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / std::numbers::pi;
}

// The vertical angle a walker's extent subtends (top edge of its top row to
// the bottom edge of its bottom row, at its horizontal centre).
double height_deg(const Extent& e, const Image& im, double px_per_cm, double d) {
  const double xc = 0.5 * (e.x0 + e.x1 + 1);
  return angle_deg(xc, e.y0, xc, e.y1 + 1, im.w, im.h, px_per_cm, d);
}

// The walkers of default21, or the same mannequins standing still in the rest pose.
plm::StimulusSet walkers(bool standing) {
  plm::StimulusSet set = *plm::builtin_stimulus_set("default21");
  set.walkers.resize(4);
  if (!standing) return set;
  for (auto& w : set.walkers) {
    plm::Pose rest;
    rest.root_translation = plm::Vec3(0, plm::mannequin_pelvis_height(), 0);
    rest.local_rotations.assign(size_t(w.loop.skeleton.joint_count()), plm::Quat::Identity());
    w.loop.frames.assign(2, rest);
  }
  return set;
}

// The primary monitor's width in pixels, as the front end sees it.
int monitor_width_px() {
  if (glfwInit() != GLFW_TRUE) return 0;
  const GLFWvidmode* mode = glfwGetVideoMode(glfwGetPrimaryMonitor());
  const int w = mode ? mode->width : 0;
  glfwTerminate();
  return w;
}

// Renders the preview of `set` at viewing distance `d` and returns its screenshot.
Image render(const plm::StimulusSet& set, double d, double width_cm, double height_deg, double spacing_deg,
             const std::string& name) {
  StudyConfig c;
  c.viewing.distance_cm = d;
  c.viewing.screen_width_cm = width_cm;
  c.viewing.walker_height_deg = height_deg;
  c.viewing.grid_spacing_deg = spacing_deg;
  c.colours.wood = {1.0f, 0.1f, 0.05f};
  c.colours.floor = c.colours.background;
  const std::string dir = std::string(PLM_BINARY_DIR) + "/gl_visual_angle_test/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WindowOptions wo;
  wo.width = 1280, wo.height = 720;
  wo.screenshot_dir = dir;
  auto s = run_preview(wo, set, c, {}, 2);
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return load_png(dir + "/preview.png");
}

}  // namespace

TEST(GlVisualAngle, WalkerHeightInThePixelsMatchesTheRequestedDegreesWithin2Percent) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  const int screen_px = monitor_width_px();
  ASSERT_GT(screen_px, 0);
  const double width_cm = 50, d = 45, want = 8, spacing = 12;
  const double px_per_cm = screen_px / width_cm;
  const Image im = render(walkers(true), d, width_cm, want, spacing, "standing");
  ASSERT_EQ(im.w, 1280) << "no screenshot";
  const Extent e = walker_extent(im, 0);
  ASSERT_GT(e.pixels, 1000) << "no walker in the top left quadrant";
  const double got = height_deg(e, im, px_per_cm, d);
  std::printf("standing walker: %d px high, %.3f deg at %.0f cm (requested %.1f deg, %+.2f %%)\n", e.y1 - e.y0 + 1,
              got, d, want, 100 * (got / want - 1));
  EXPECT_NEAR(got / want, 1.0, 0.02);
  // Every quadrant alike; the vertical neighbours' mid-heights are `spacing` apart.
  const Extent below = walker_extent(im, 2);
  EXPECT_NEAR(height_deg(below, im, px_per_cm, d) / want, 1.0, 0.02);
  const double xc = 0.5 * (e.x0 + e.x1 + 1);
  const double gap = angle_deg(xc, 0.5 * (e.y0 + e.y1 + 1), xc, 0.5 * (below.y0 + below.y1 + 1), im.w, im.h,
                               px_per_cm, d);
  std::printf("vertical neighbours' centres %.3f deg apart (requested %.1f deg)\n", gap, spacing);
  EXPECT_NEAR(gap / spacing, 1.0, 0.02);

  // Negative control: rendered for 10 % farther away, the walker seen from
  // the stated distance is outside the band.
  const Image far = render(walkers(true), d * 1.1, width_cm, want, spacing, "farther");
  const Extent ef = walker_extent(far, 0);
  const double off = height_deg(ef, far, px_per_cm, d);
  std::printf("rendered for %.1f cm, seen from %.0f cm: %.3f deg (%+.2f %%)\n", d * 1.1, d, off,
              100 * (off / want - 1));
  EXPECT_GT(std::abs(off / want - 1.0), 0.02);

  // Walking figures, sized by the same standing mannequin, vary by a few per
  // cent over the gait cycle (bent knees lower the head; the near foot reaches lower).
  const Image walking = render(walkers(false), d, width_cm, want, spacing, "walking");
  for (int q = 0; q < 4; ++q) {
    const double h = height_deg(walker_extent(walking, q), walking, px_per_cm, d);
    std::printf("walking walker %d: %.3f deg (%+.2f %%)\n", q, h, 100 * (h / want - 1));
    EXPECT_NEAR(h / want, 1.0, 0.06) << "quadrant " << q;
  }
}
