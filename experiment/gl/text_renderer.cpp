#include "experiment/gl/text_renderer.h"

#include <epoxy/gl.h>
#include <cairo.h>
#include <fontconfig/fontconfig.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "experiment/gl/gl_util.h"
#include "experiment/screen_text.h"

namespace plm {

namespace {

// The figures' face (plot/cairo_canvas.cpp): DejaVu Sans covers Latin with
// every European diacritic, Greek and Cyrillic.
constexpr const char* kFace = "DejaVu Sans";
constexpr size_t kMaxCached = 64;  // textures kept (texts of a few screens, labels, the form's fields)

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 a_pos;  // pixels, origin top-left
layout(location = 1) in vec2 a_uv;
uniform vec2 u_fb;                   // framebuffer size, pixels
out vec2 v_uv;
void main() {
  v_uv = a_uv;
  gl_Position = vec4(a_pos.x / u_fb.x * 2.0 - 1.0, 1.0 - a_pos.y / u_fb.y * 2.0, 0.0, 1.0);
}
)";

// The texture holds coverage (0..1) in its red channel.
const char* kFragment = R"(#version 330 core
in vec2 v_uv;
uniform vec4 u_colour;
uniform sampler2D u_tex;
out vec4 o_colour;
void main() { o_colour = vec4(u_colour.rgb, u_colour.a * texture(u_tex, v_uv).r); }
)";

cairo_t* as_cairo(void* p) { return static_cast<cairo_t*>(p); }

void set_font(cairo_t* cr, double size_px, bool bold) {
  cairo_select_font_face(cr, kFace, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}

double advance(cairo_t* cr, const std::string& text, double size_px, bool bold) {
  if (text.empty()) return 0;
  set_font(cr, size_px, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

// The family fontconfig gives for the face ("" when it finds nothing).
std::string matched_family() {
  std::string family;
  FcPattern* pattern = FcNameParse(reinterpret_cast<const FcChar8*>(kFace));
  if (!pattern) return family;
  FcConfigSubstitute(nullptr, pattern, FcMatchPattern);
  FcDefaultSubstitute(pattern);
  FcResult result = FcResultNoMatch;
  FcPattern* match = FcFontMatch(nullptr, pattern, &result);
  FcChar8* name = nullptr;
  if (match && FcPatternGetString(match, FC_FAMILY, 0, &name) == FcResultMatch && name)
    family = reinterpret_cast<const char*>(name);
  if (match) FcPatternDestroy(match);
  FcPatternDestroy(pattern);
  return family;
}

std::string size_key(float v) { return std::to_string(std::lround(double(v) * 16)); }

}  // namespace

TextRenderer::~TextRenderer() { release(); }

void TextRenderer::release() {
  for (auto& [key, t] : cache_) glDeleteTextures(1, &t.id);
  cache_.clear();
  if (white_) glDeleteTextures(1, &white_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (program_) glDeleteProgram(program_);
  vao_ = vbo_ = program_ = white_ = 0;
  if (measure_) cairo_destroy(as_cairo(measure_));
  if (measure_surface_) cairo_surface_destroy(static_cast<cairo_surface_t*>(measure_surface_));
  measure_ = measure_surface_ = nullptr;
}

Status TextRenderer::init() {
  family_ = matched_family();
  if (family_.empty())
    return InputError{"fonts", "", "fontconfig finds no font for on-screen text (install fonts-dejavu-core)"};
  static bool warned = false;
  if (family_ != kFace && !warned) {
    warned = true;
    std::fprintf(stderr, "warning: %s is not installed; on-screen text uses %s (install fonts-dejavu-core)\n", kFace,
                 family_.c_str());
  }
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  measure_surface_ = s;
  measure_ = cairo_create(s);
  if (cairo_status(as_cairo(measure_)) != CAIRO_STATUS_SUCCESS)
    return InputError{"cairo", "text", "cannot create a cairo context for measuring text"};

  auto p = link_program(kVertex, kFragment, "text");
  if (!p) return p.error();
  program_ = *p;
  u_fb_ = glGetUniformLocation(program_, "u_fb");
  u_colour_ = glGetUniformLocation(program_, "u_colour");
  u_tex_ = glGetUniformLocation(program_, "u_tex");
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glGenBuffers(1, &vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(6 * 4 * sizeof(float)), nullptr, GL_STREAM_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
  glBindVertexArray(0);
  // Solid fills sample a white texel.
  const unsigned char white = 255;
  glGenTextures(1, &white_);
  glBindTexture(GL_TEXTURE_2D, white_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, 1, 1, 0, GL_RED, GL_UNSIGNED_BYTE, &white);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return InputError{"opengl", "text", "error " + std::to_string(e) + " while creating the text buffers"};
  return Ok{};
}

float TextRenderer::line_width(const std::string& text, float size_px, bool bold) {
  if (!measure_) return 0;
  return float(advance(as_cairo(measure_), text, size_px, bold));
}

namespace {

// The lines of a text as drawn: markup parsed and wrapped, or one plain line.
std::vector<experiment::TextLine> layout_lines(cairo_t* m, const std::string& text, bool plain, bool plain_bold,
                                               float size_px, float max_width_px) {
  using experiment::TextLine;
  if (plain) {
    TextLine l;
    if (!text.empty()) l.runs.push_back({text, plain_bold});
    return {l};
  }
  return experiment::wrap_lines(experiment::parse_markup(text), max_width_px,
                                [&](const std::string& s, bool bold, double rel) { return advance(m, s, size_px * rel, bold); });
}

double line_box(cairo_t* m, double size_px, cairo_font_extents_t* fe) {
  set_font(m, size_px, false);
  cairo_font_extents(m, fe);
  return fe->height;
}

}  // namespace

float TextRenderer::block_height(const std::string& markup, float size_px, float max_width_px) {
  if (!measure_) return 0;
  cairo_t* m = as_cairo(measure_);
  double h = 0;
  for (const auto& l : layout_lines(m, markup, false, false, size_px, max_width_px)) {
    cairo_font_extents_t fe;
    h += line_box(m, size_px * l.size, &fe);
  }
  return float(h);
}

void TextRenderer::evict() {
  while (cache_.size() >= kMaxCached) {
    auto oldest = std::min_element(cache_.begin(), cache_.end(),
                                   [](const auto& a, const auto& b) { return a.second.used < b.second.used; });
    glDeleteTextures(1, &oldest->second.id);
    cache_.erase(oldest);
  }
}

const TextRenderer::Texture& TextRenderer::texture(const std::string& key, const std::string& text, bool plain_bold,
                                                   float size_px, float max_width_px, TextAlign align) {
  if (auto it = cache_.find(key); it != cache_.end()) {
    it->second.used = ++clock_;
    return it->second;
  }
  evict();
  cairo_t* m = as_cairo(measure_);
  const bool plain = key[0] == 'l';
  const auto lines = layout_lines(m, text, plain, plain_bold, size_px, max_width_px);
  std::vector<double> widths, heights, ascents;
  double width = 0, height = 0;
  for (const auto& l : lines) {
    double w = 0;
    for (const auto& r : l.runs) w += advance(m, r.text, size_px * l.size, r.bold);
    cairo_font_extents_t fe;
    heights.push_back(line_box(m, size_px * l.size, &fe));
    ascents.push_back(fe.ascent);
    widths.push_back(w);
    width = std::max(width, w);
    height += heights.back();
  }
  // A pixel of margin on each side: antialiased edges are not cut off.
  const int W = std::max(1, int(std::ceil(width)) + 2), H = std::max(1, int(std::ceil(height)) + 2);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_A8, W, H);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgba(cr, 1, 1, 1, 1);
  double y = 1;
  for (size_t i = 0; i < lines.size(); ++i) {
    double x = align == TextAlign::left ? 1 : align == TextAlign::right ? W - 1 - widths[i] : (W - widths[i]) / 2;
    for (const auto& r : lines[i].runs) {
      set_font(cr, size_px * lines[i].size, r.bold);
      cairo_move_to(cr, std::round(x), std::round(y + ascents[i]));
      cairo_show_text(cr, r.text.c_str());
      x += advance(cr, r.text, size_px * lines[i].size, r.bold);
    }
    y += heights[i];
  }
  cairo_surface_flush(surface);
  Texture t;
  t.w = W, t.h = H, t.used = ++clock_;
  glGenTextures(1, &t.id);
  glBindTexture(GL_TEXTURE_2D, t.id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, cairo_image_surface_get_stride(surface));  // A8: one byte a pixel
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, W, H, 0, GL_RED, GL_UNSIGNED_BYTE, cairo_image_surface_get_data(surface));
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  return cache_.emplace(key, t).first->second;
}

void TextRenderer::draw_block(const std::string& markup, float cx, float cy, float size_px, float max_width_px,
                              const Rgb& colour, int fb_w, int fb_h) {
  if (!program_ || markup.empty()) return;
  const std::string key = "b" + size_key(size_px) + "/" + size_key(max_width_px) + "/" + markup;
  const Texture& t = texture(key, markup, false, size_px, max_width_px, TextAlign::centre);
  draw_texture(t.id, std::round(cx - t.w / 2.0f), std::round(cy - t.h / 2.0f), float(t.w), float(t.h), colour, 1.0f,
               fb_w, fb_h);
}

void TextRenderer::draw_line(const std::string& text, float x, float y, float size_px, bool bold, TextAlign align,
                             const Rgb& colour, int fb_w, int fb_h) {
  if (!program_ || text.empty()) return;
  const std::string key = std::string("l") + (bold ? "b" : "n") + size_key(size_px) + "/" + text;
  const Texture& t = texture(key, text, bold, size_px, 0, TextAlign::left);
  // The texture has a pixel of margin left of the text.
  const float left = align == TextAlign::left ? x - 1 : align == TextAlign::right ? x - t.w + 1 : x - t.w / 2.0f;
  draw_texture(t.id, std::round(left), std::round(y - t.h / 2.0f), float(t.w), float(t.h), colour, 1.0f, fb_w, fb_h);
}

void TextRenderer::fill_rect(float x, float y, float w, float h, const Rgb& colour, float alpha, int fb_w, int fb_h) {
  if (!program_) return;
  draw_texture(white_, x, y, w, h, colour, alpha, fb_w, fb_h);
}

void TextRenderer::draw_texture(unsigned id, float x, float y, float w, float h, const Rgb& colour, float alpha,
                                int fb_w, int fb_h) {
  const float v[6][4] = {{x, y, 0, 0},     {x + w, y, 1, 0},     {x + w, y + h, 1, 1},
                         {x, y, 0, 0},     {x + w, y + h, 1, 1}, {x, y + h, 0, 1}};
  glViewport(0, 0, fb_w, fb_h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(program_);
  glUniform2f(u_fb_, float(fb_w), float(fb_h));
  glUniform4f(u_colour_, colour[0], colour[1], colour[2], alpha);
  glUniform1i(u_tex_, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, id);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof(v), v);
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_BLEND);
}

}  // namespace plm
