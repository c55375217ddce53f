#pragma once
// On-screen text with stb_easy_font: scaled, centred line by line, drawn as
// solid quads (instruction, fixation, pause and end screens; walker ids).
// Needs a current OpenGL 3.3 core context.
#include <string>
#include <vector>

#include "experiment/gl/mannequin_renderer.h"
#include "stimuli/result.h"

namespace plm {

class TextRenderer {
 public:
  TextRenderer() = default;
  TextRenderer(const TextRenderer&) = delete;
  TextRenderer& operator=(const TextRenderer&) = delete;
  ~TextRenderer();  // context must still be current

  Status init();
  void release();

  // Draws `text` (lines split at '\n', each centred horizontally) with the
  // block's centre at (cx, cy) in framebuffer pixels, origin top-left, in a
  // framebuffer of fb_w by fb_h. `scale` is pixels per font unit (a capital
  // is 7 units tall, lines are 12 apart). Text beyond the scratch buffer's
  // capacity (about 3000 characters) is cut off.
  void draw_centred(const std::string& text, float cx, float cy, float scale, const Rgb& colour, int fb_w,
                    int fb_h);

  // Fills a rectangle (pixels, origin top-left) with colour at opacity alpha.
  void fill_rect(float x, float y, float w, float h, const Rgb& colour, float alpha, int fb_w, int fb_h);

  // Size of the text block in font units (widest line, lines × 12).
  static float block_width(const std::string& text);
  static float block_height(const std::string& text);

 private:
  void draw_quads(int quads, float ox, float oy, float scale, const Rgb& colour, float alpha, int fb_w, int fb_h);

  unsigned program_ = 0, vao_ = 0, vbo_ = 0, ebo_ = 0;
  int u_offset_ = -1, u_scale_ = -1, u_fb_ = -1, u_colour_ = -1;
  std::vector<char> scratch_;  // stb_easy_font output: 4 vertices × 16 bytes per quad
  std::string line_;           // one line, NUL-terminated for stb
};

}  // namespace plm
