#include "experiment/gl/text_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>

#include "experiment/gl/gl_util.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace plm {

namespace {

constexpr int kMaxQuads = 64 * 1024;  // about 3000 characters (stb: ~270 bytes each)
constexpr int kVertexBytes = 16;      // x, y, z floats + RGBA bytes
constexpr float kLineUnits = 12.0f;   // stb_easy_font's line advance

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 a_pos;  // font units, y down
uniform vec2 u_offset;  // pixels, origin top-left
uniform float u_scale;  // pixels per font unit
uniform vec2 u_fb;      // framebuffer size, pixels
void main() {
  vec2 px = u_offset + a_pos * u_scale;
  gl_Position = vec4(px.x / u_fb.x * 2.0 - 1.0, 1.0 - px.y / u_fb.y * 2.0, 0.0, 1.0);
}
)";

const char* kFragment = R"(#version 330 core
uniform vec4 u_colour;
out vec4 o_colour;
void main() { o_colour = u_colour; }
)";

// Calls f(line, index) for each '\n'-separated line.
template <class F>
void for_each_line(const std::string& text, F f) {
  size_t start = 0;
  int i = 0;
  while (true) {
    const size_t nl = text.find('\n', start);
    f(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start), i++);
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
}

}  // namespace

TextRenderer::~TextRenderer() { release(); }

void TextRenderer::release() {
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (ebo_) glDeleteBuffers(1, &ebo_);
  if (program_) glDeleteProgram(program_);
  vao_ = vbo_ = ebo_ = program_ = 0;
}

Status TextRenderer::init() {
  auto p = link_program(kVertex, kFragment, "text");
  if (!p) return p.error();
  program_ = *p;
  u_offset_ = glGetUniformLocation(program_, "u_offset");
  u_scale_ = glGetUniformLocation(program_, "u_scale");
  u_fb_ = glGetUniformLocation(program_, "u_fb");
  u_colour_ = glGetUniformLocation(program_, "u_colour");
  scratch_.assign(size_t(kMaxQuads) * 4 * kVertexBytes, 0);
  line_.reserve(4096);
  // Quads to triangles once: 0 1 2, 0 2 3 for every quad.
  std::vector<unsigned> idx;
  idx.reserve(size_t(kMaxQuads) * 6);
  for (unsigned q = 0; q < unsigned(kMaxQuads); ++q)
    idx.insert(idx.end(), {4 * q, 4 * q + 1, 4 * q + 2, 4 * q, 4 * q + 2, 4 * q + 3});
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glGenBuffers(1, &vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(scratch_.size()), nullptr, GL_STREAM_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, kVertexBytes, nullptr);
  glGenBuffers(1, &ebo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(unsigned)), idx.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return InputError{"opengl", "text", "error " + std::to_string(e) + " while creating the text buffers"};
  return Ok{};
}

float TextRenderer::block_width(const std::string& text) {
  float w = 0;
  std::string line;
  for_each_line(text, [&](const std::string& l, int) {
    line = l;
    w = std::max(w, float(stb_easy_font_width(line.data())));
  });
  return w;
}

float TextRenderer::block_height(const std::string& text) {
  int lines = 0;
  for_each_line(text, [&](const std::string&, int) { ++lines; });
  // The last line is only as tall as its glyphs (7 units), not a full advance.
  return (lines - 1) * kLineUnits + 7.0f;
}

void TextRenderer::draw_centred(const std::string& text, float cx, float cy, float scale, const Rgb& colour,
                                int fb_w, int fb_h) {
  if (!program_ || text.empty()) return;
  const float top = -block_height(text) / 2;
  int quads = 0;
  for_each_line(text, [&](const std::string& l, int i) {
    line_.assign(l);
    const float w = float(stb_easy_font_width(line_.data()));
    const size_t used = size_t(quads) * 4 * kVertexBytes;
    quads += stb_easy_font_print(-w / 2, top + i * kLineUnits, line_.data(), nullptr, scratch_.data() + used,
                                 int(scratch_.size() - used));
  });
  draw_quads(quads, cx, cy, scale, colour, 1.0f, fb_w, fb_h);
}

void TextRenderer::fill_rect(float x, float y, float w, float h, const Rgb& colour, float alpha, int fb_w,
                             int fb_h) {
  if (!program_) return;
  float* v = reinterpret_cast<float*>(scratch_.data());
  const float corners[4][2] = {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}};
  for (int i = 0; i < 4; ++i) v[4 * i] = corners[i][0], v[4 * i + 1] = corners[i][1], v[4 * i + 2] = 0;
  draw_quads(1, 0, 0, 1, colour, alpha, fb_w, fb_h);
}

void TextRenderer::draw_quads(int quads, float ox, float oy, float scale, const Rgb& colour, float alpha, int fb_w,
                              int fb_h) {
  if (quads <= 0) return;
  glViewport(0, 0, fb_w, fb_h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(program_);
  glUniform2f(u_offset_, ox, oy);
  glUniform1f(u_scale_, scale);
  glUniform2f(u_fb_, float(fb_w), float(fb_h));
  glUniform4f(u_colour_, colour[0], colour[1], colour[2], alpha);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(size_t(quads) * 4 * kVertexBytes), scratch_.data());
  glDrawElements(GL_TRIANGLES, quads * 6, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  glDisable(GL_BLEND);
}

}  // namespace plm
