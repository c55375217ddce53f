#pragma once
// A tiny RGB canvas for the report's figures: rectangles, lines, discs, text
// (stb_easy_font glyphs) and PNG encoding (stb_image_write), nothing more.
#include <array>
#include <string>
#include <vector>

namespace plm::analysis {

using Rgb = std::array<unsigned char, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // 3*width*height bytes, row-major, top row first
};

Image make_image(int width, int height, Rgb background);
// Fills pixels [x0, x1) by [y0, y1), clipped to the image.
void fill_rect(Image& im, int x0, int y0, int x1, int y1, Rgb c);
// A line of `thickness` pixels; `dash` > 0 draws dashes of that many pixels.
void draw_line(Image& im, double x0, double y0, double x1, double y1, Rgb c, int thickness = 1, int dash = 0);
void fill_disc(Image& im, double cx, double cy, double r, Rgb c);
// Text with its top-left corner at (x, y); glyphs are about 7*scale pixels tall.
void draw_text(Image& im, int x, int y, const std::string& text, Rgb c, int scale = 1);
int text_width(const std::string& text, int scale = 1);
// Text rotated 90 degrees counter-clockwise (reads bottom to top), its bottom-left at (x, y).
void draw_text_vertical(Image& im, int x, int y, const std::string& text, Rgb c, int scale = 1);

// PNG file bytes of the image.
std::vector<unsigned char> encode_png(const Image& im);

}  // namespace plm::analysis
