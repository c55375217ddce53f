#include "analysis/raster.h"

#include "stimuli/png.h"

#include <algorithm>
#include <cmath>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
// stb_easy_font is header-only and all-static; PNG encoding is stimuli/png's.
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace plm::analysis {

Image make_image(int w, int h, Rgb bg) {
  Image im{w, h, std::vector<unsigned char>(static_cast<size_t>(3) * w * h)};
  for (size_t i = 0; i < im.rgb.size(); i += 3) std::copy(bg.begin(), bg.end(), im.rgb.begin() + i);
  return im;
}

void fill_rect(Image& im, int x0, int y0, int x1, int y1, Rgb c) {
  x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(im.width, x1), y1 = std::min(im.height, y1);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) std::copy(c.begin(), c.end(), im.rgb.begin() + 3 * (static_cast<size_t>(y) * im.width + x));
}

void draw_line(Image& im, double x0, double y0, double x1, double y1, Rgb c, int thickness, int dash) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
  const int h0 = thickness / 2;
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    // Dashes: skip every other run of `dash` pixels along the line.
    if (dash > 0 && static_cast<int>(t * len / dash) % 2 == 1) continue;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    fill_rect(im, x - h0, y - h0, x - h0 + thickness, y - h0 + thickness, c);
  }
}

void fill_disc(Image& im, double cx, double cy, double r, Rgb c) {
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r) + 1; ++y)
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r) + 1; ++x)
      if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) <= r * r) fill_rect(im, x, y, x + 1, y + 1, c);
}

namespace {

// The glyph quads stb_easy_font produces; each quad is an axis-aligned rectangle.
struct Quad {
  float x0, y0, x1, y1;
};

std::vector<Quad> glyph_quads(const std::string& text) {
  // Up to 16 quads (64 bytes each) per glyph; a short buffer silently cuts the text.
  std::vector<char> buf(text.size() * 16 * 64 + 64);
  const int n = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buf.data(), static_cast<int>(buf.size()));
  std::vector<Quad> q;
  const float* v = reinterpret_cast<const float*>(buf.data());
  for (int i = 0; i < n; ++i) {
    const float* p = v + i * 16;  // 4 vertices of x, y, z, colour
    q.push_back({std::min(p[0], p[8]), std::min(p[1], p[9]), std::max(p[0], p[8]), std::max(p[1], p[9])});
  }
  return q;
}

}  // namespace

void draw_text(Image& im, int x, int y, const std::string& text, Rgb c, int scale) {
  for (const Quad& q : glyph_quads(text))
    fill_rect(im, x + static_cast<int>(q.x0 * scale), y + static_cast<int>(q.y0 * scale),
              x + static_cast<int>(q.x1 * scale), y + static_cast<int>(q.y1 * scale), c);
}

void draw_text_vertical(Image& im, int x, int y, const std::string& text, Rgb c, int scale) {
  // Rotate each glyph rectangle: (u, v) -> (x + v, y - u).
  for (const Quad& q : glyph_quads(text))
    fill_rect(im, x + static_cast<int>(q.y0 * scale), y - static_cast<int>(q.x1 * scale),
              x + static_cast<int>(q.y1 * scale), y - static_cast<int>(q.x0 * scale), c);
}

int text_width(const std::string& text, int scale) {
  return stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
}

std::vector<unsigned char> encode_png(const Image& im) { return encode_png_rgb(im.width, im.height, im.rgb); }

}  // namespace plm::analysis
