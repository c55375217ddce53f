#include "experiment/gl/screen_painter.h"

#include <epoxy/gl.h>

#include <algorithm>

#include "stimuli/forward_kinematics.h"

namespace plm::experiment {

namespace {

plm::Rgb to_float(const experiment::Rgb& c) { return {float(c[0]), float(c[1]), float(c[2])}; }

plm::Rgb scaled(const experiment::Rgb& c, double k) {
  return {float(std::clamp(c[0] * k, 0.0, 1.0)), float(std::clamp(c[1] * k, 0.0, 1.0)),
          float(std::clamp(c[2] * k, 0.0, 1.0))};
}

void clear_rect(const PixelRect& r, const plm::Rgb& c) {
  glScissor(r.x, r.y, r.w, r.h);
  glClearColor(c[0], c[1], c[2], 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
}

}  // namespace

MannequinLook look_from(const StudyConfig& config) {
  MannequinLook look;
  look.background = to_float(config.colours.background);
  look.floor = to_float(config.colours.floor);
  // Light and dark wood around the configured mean colour: the grain's range.
  look.wood_light = scaled(config.colours.wood, 1.12);
  look.wood_dark = scaled(config.colours.wood, 0.80);
  return look;
}

ViewCamera camera_from(const StudyConfig& config) {
  ViewCamera c;
  c.distance_m = config.camera.distance_m;
  c.height_m = config.camera.height_m;
  c.target_height_m = config.camera.target_height_m;
  c.fov_deg = config.camera.fov_deg;
  c.yaw_deg = config.camera.yaw_deg;
  return c;
}

Status ScreenPainter::init(const StudyConfig& config) {
  config_ = config;
  look_ = look_from(config);
  camera_ = camera_from(config);
  selection_ = to_float(config.colours.selection);
  text_ = to_float(config.colours.text);
  if (auto s = mannequin_.init(); !s) return s;
  return text_renderer_.init();
}

float ScreenPainter::text_scale(int fb_h) const {
  // About 3 % of the screen height per capital letter (7 font units).
  return std::max(2.0f, float(fb_h) * 0.03f / 7.0f);
}

void ScreenPainter::clear(int fb_w, int fb_h) {
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, fb_w, fb_h);
  glClearColor(look_.background[0], look_.background[1], look_.background[2], 1.0f);
  glClearDepth(1.0);
  glClearStencil(0);
  // Clear stencil with depth although nothing uses it: in a packed
  // depth-stencil buffer a depth-only clear is a masked read-modify-write of
  // every pixel, which on a software rasteriser cost half of an empty frame.
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
}

void ScreenPainter::draw_text_screen(const std::string& text, bool large, int fb_w, int fb_h) {
  clear(fb_w, fb_h);
  const float scale = text_scale(fb_h) * (large ? 1.6f : 1.0f);
  text_renderer_.draw_centred(text, fb_w * 0.5f, fb_h * 0.5f, scale, text_, fb_w, fb_h);
}

void ScreenPainter::draw_grid(const GridFrame& f, int fb_w, int fb_h) {
  clear(fb_w, fb_h);
  // Selection: a coloured frame, drawn as the quadrant cleared in the
  // selection colour with its inside cleared back to the background.
  const int border = std::max(4, fb_h / 120);
  glEnable(GL_SCISSOR_TEST);
  for (int p = 0; p < 4; ++p) {
    if (!f.selected[size_t(p)]) continue;
    // Four strips, not the whole quadrant: a scissored clear is a drawn quad,
    // and filling a quarter of the screen twice costs a software renderer ~1 ms.
    const PixelRect r = quadrant_rect(p, fb_w, fb_h);
    clear_rect({r.x, r.y, r.w, border}, selection_);
    clear_rect({r.x, r.y + r.h - border, r.w, border}, selection_);
    clear_rect({r.x, r.y + border, border, r.h - 2 * border}, selection_);
    clear_rect({r.x + r.w - border, r.y + border, border, r.h - 2 * border}, selection_);
  }
  glDisable(GL_SCISSOR_TEST);
  for (int p = 0; p < 4; ++p) {
    const Walker* w = f.walkers[size_t(p)];
    if (!w || w->loop.frames.empty()) continue;
    const Pose pose = sample_loop(w->loop, f.loop_time_s[size_t(p)]);
    const GlobalPose g = forward_kinematics(w->loop.skeleton, pose);
    PixelRect r = quadrant_rect(p, fb_w, fb_h);
    if (f.selected[size_t(p)]) r = {r.x + border, r.y + border, r.w - 2 * border, r.h - 2 * border};
    mannequin_.draw(r, g, camera_, look_);
  }
  const float scale = text_scale(fb_h) * 0.8f;
  for (int p = 0; p < 4; ++p) {
    if (f.labels[size_t(p)].empty()) continue;
    const auto c = quadrant_centre(p, fb_w, fb_h);
    text_renderer_.draw_centred(f.labels[size_t(p)], float(c[0]), float(c[1] - fb_h * 0.25 + 12 * scale), scale,
                                text_, fb_w, fb_h);
  }
  if (!f.banner.empty())
    text_renderer_.draw_centred(f.banner, fb_w * 0.5f, 10 * scale, scale, text_, fb_w, fb_h);
}

bool grid_for_trial(const ScreenState& s, const StimulusSet& set, double elapsed_s, GridFrame& frame) {
  bool ok = true;
  for (size_t p = 0; p < 4; ++p) {
    const Walker* w = set.find(s.walkers[p]);
    frame.walkers[p] = w;
    if (!w) {
      ok = false;
      continue;
    }
    const double period = w->loop.duration();
    frame.loop_time_s[p] = elapsed_s + s.phases[p] * period;
    frame.selected[p] = s.selected[p];
  }
  return ok;
}

}  // namespace plm::experiment
