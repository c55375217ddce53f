#include "experiment/gl/screen_painter.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>

#include "experiment/screen_text.h"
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
  look.wood_light = wood_light_of(config.colours.wood);
  look.wood_dark = wood_dark_of(config.colours.wood);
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
  error_ = to_float(config.colours.error);
  if (auto s = mannequin_.init(); !s) return s;
  return text_renderer_.init();
}

float ScreenPainter::text_px(int fb_h) const {
  // Capital letters about 3 % of the screen height (DejaVu Sans: caps are 0.73 em).
  return std::max(14.0f, float(fb_h) * 0.03f / 0.73f);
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
  const float px = text_px(fb_h) * (large ? 1.6f : 1.0f);
  text_renderer_.draw_block(text, fb_w * 0.5f, fb_h * 0.5f, px, fb_w * 0.9f, text_, fb_w, fb_h);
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
    const PixelRect r = cell(p, fb_w, fb_h).frame;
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
    const Cell c = cell(p, fb_w, fb_h);
    PixelRect r = c.viewport;
    if (f.selected[size_t(p)] && !c.fixed_size) r = {r.x + border, r.y + border, r.w - 2 * border, r.h - 2 * border};
    mannequin_.draw(r, g, c.camera, look_);
  }
  const float px = text_px(fb_h) * 0.8f;
  for (int p = 0; p < 4; ++p) {
    if (f.labels[size_t(p)].empty()) continue;
    const auto c = quadrant_centre(p, fb_w, fb_h);
    text_renderer_.draw_line(f.labels[size_t(p)], float(c[0]), float(c[1] - fb_h * 0.25 + 1.2 * px), px, false,
                             TextAlign::centre, text_, fb_w, fb_h);
  }
  if (!f.banner.empty())
    text_renderer_.draw_line(f.banner, fb_w * 0.5f, 1.0f * px, px, false, TextAlign::centre, text_, fb_w, fb_h);
}

ScreenPainter::Cell ScreenPainter::cell(int p, int fb_w, int fb_h) const {
  Cell c;
  c.camera = camera_;
  if (!geometry_.known) {
    c.frame = c.viewport = quadrant_rect(p, fb_w, fb_h);
    return c;
  }
  // In degrees: the selection frame is the walker's square of the grid; the
  // viewport is centred on the walker and large enough for its gait (its
  // size does not change the figure's, which the projection fixes).
  const DegreeLayout L = degree_layout(config_.viewing, geometry_, fb_w, fb_h);
  const auto centre = L.centres[size_t(p)];
  auto square = [&](double side) {
    const int s = std::max(1, int(std::lround(side)));
    return PixelRect{int(std::lround(centre[0] - s / 2.0)), int(std::lround(centre[1] - s / 2.0)), s, s};
  };
  c.frame = square(L.spacing_px);
  c.viewport = square(std::max(L.spacing_px, 1.3 * L.walker_height_px));
  c.camera.figure_height_px = L.walker_height_px;
  c.fixed_size = true;
  return c;
}

double ScreenPainter::walker_height_px(int fb_w, int fb_h) const {
  const Cell c = cell(0, fb_w, fb_h);
  return mannequin_.standing_height_px(c.viewport, c.camera);
}

void ScreenPainter::draw_form(const ParticipantForm& form, const std::string& heading, int fb_w, int fb_h,
                              FormLayout& layout) {
  clear(fb_w, fb_h);
  const float base = text_px(fb_h) * 0.85f;
  TextRenderer& tr = text_renderer_;
  layout = form_layout(
      form, fb_w, fb_h, base, [&](const std::string& s, float px) { return tr.line_width(s, px, false); },
      [&](float w) { return tr.block_height(heading, base, w); });
  const FormLayout& L = layout;
  const float px = L.text_px;
  tr.draw_block(heading, L.heading.x + L.heading.w / 2, L.heading.y + L.heading.h / 2, base, L.heading.w, text_, fb_w,
                fb_h);
  const plm::Rgb box = scaled(config_.colours.background, 0.72), dark{0.08f, 0.08f, 0.08f};
  const float edge = std::max(2.0f, px * 0.12f);
  // A frame of the selection colour around a focused control.
  auto frame = [&](const FormRect& r) {
    tr.fill_rect(r.x - edge, r.y - edge, r.w + 2 * edge, edge, selection_, 1, fb_w, fb_h);
    tr.fill_rect(r.x - edge, r.y + r.h, r.w + 2 * edge, edge, selection_, 1, fb_w, fb_h);
    tr.fill_rect(r.x - edge, r.y, edge, r.h, selection_, 1, fb_w, fb_h);
    tr.fill_rect(r.x + r.w, r.y, edge, r.h, selection_, 1, fb_w, fb_h);
  };
  for (int i = 0; i < form.size() && i < int(L.rows.size()); ++i) {
    const DemographicField& f = form.fields()[size_t(i)];
    const FormLayout::Row& row = L.rows[size_t(i)];
    const float cy = row.label.y + row.label.h / 2;
    const bool focused = form.focus() == i;
    tr.draw_line(form_label(f), row.label.x, cy, px, focused, TextAlign::left, text_, fb_w, fb_h);
    if (f.kind == FieldKind::choice) {
      for (size_t o = 0; o < row.options.size(); ++o) {
        const FormRect& r = row.options[o];
        const bool picked = form.choice(i) == int(o);
        tr.fill_rect(r.x, r.y, r.w, r.h, picked ? selection_ : box, 1, fb_w, fb_h);
        tr.draw_line(f.options[o], r.x + r.w / 2, r.y + r.h / 2, px, picked, TextAlign::centre, picked ? dark : text_,
                     fb_w, fb_h);
      }
      if (focused) frame(row.input);
    } else {
      const FormRect& r = row.input;
      tr.fill_rect(r.x, r.y, r.w, r.h, box, 1, fb_w, fb_h);
      if (focused) frame(r);
      const std::string value = form.text(i);
      const float pad = 0.4f * px;
      tr.draw_line(value, r.x + pad, r.y + r.h / 2, px, false, TextAlign::left, text_, fb_w, fb_h);
      if (focused) {
        // The caret before the character at the cursor.
        const std::u32string cps = decode_utf8(value);
        const std::string before = encode_utf8(std::u32string_view(cps).substr(0, size_t(form.cursor(i))));
        const float x = r.x + pad + tr.line_width(before, px, false);
        tr.fill_rect(std::round(x), r.y + 0.2f * r.h, std::max(1.0f, px * 0.08f), 0.6f * r.h, text_, 1, fb_w, fb_h);
      }
    }
    const std::string problem = form.error(i);
    if (!problem.empty())
      tr.draw_line(problem, row.error.x, cy, px * 0.9f, false, TextAlign::left, error_, fb_w, fb_h);
  }
  const bool on_submit = form.focus() >= form.size();
  const FormRect& b = L.submit;
  tr.fill_rect(b.x, b.y, b.w, b.h, on_submit ? selection_ : box, 1, fb_w, fb_h);
  tr.draw_line(form.submit_label(), b.x + b.w / 2, b.y + b.h / 2, px, true, TextAlign::centre,
               on_submit ? dark : text_, fb_w, fb_h);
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
