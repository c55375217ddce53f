#pragma once
// On-screen text in a real font: DejaVu Sans (found through fontconfig, the
// face the figures of plot/ use), rasterised with cairo into a coverage
// texture once per distinct text and size, and drawn as one textured quad.
// Any UTF-8 text the font covers renders (Czech, German, Greek, Cyrillic...).
// Texts are markup (experiment/screen_text.h: headings, bold). Needs a
// current OpenGL 3.3 core context; used from the thread that owns it.
#include <cstdint>
#include <string>
#include <unordered_map>

#include "experiment/gl/mannequin_renderer.h"
#include "stimuli/result.h"

namespace plm {

enum class TextAlign { left, centre, right };

class TextRenderer {
 public:
  TextRenderer() = default;
  TextRenderer(const TextRenderer&) = delete;
  TextRenderer& operator=(const TextRenderer&) = delete;
  ~TextRenderer();  // context must still be current

  // Fails without a usable font. Warns once on stderr when fontconfig
  // substitutes another family for DejaVu Sans.
  Status init();
  void release();
  // The family fontconfig matched for "DejaVu Sans" (after init).
  const std::string& font_family() const { return family_; }

  // A block of markup text (lines split at '\n', each centred horizontally;
  // lines wider than max_width_px wrapped at spaces) with its centre at
  // (cx, cy) in framebuffer pixels, origin top-left. size_px is the font
  // size (em) of plain text; headings are larger.
  void draw_block(const std::string& markup, float cx, float cy, float size_px, float max_width_px,
                  const Rgb& colour, int fb_w, int fb_h);
  // One line of plain text (no markup), vertically centred on y; x is its
  // left edge, centre or right edge as `align` says.
  void draw_line(const std::string& text, float x, float y, float size_px, bool bold, TextAlign align,
                 const Rgb& colour, int fb_w, int fb_h);

  // Width in pixels of one line of plain text.
  float line_width(const std::string& text, float size_px, bool bold);
  // Height in pixels of the block draw_block would draw.
  float block_height(const std::string& markup, float size_px, float max_width_px);

  // Fills a rectangle (pixels, origin top-left) with colour at opacity alpha.
  void fill_rect(float x, float y, float w, float h, const Rgb& colour, float alpha, int fb_w, int fb_h);

 private:
  struct Texture {
    unsigned id = 0;
    int w = 0, h = 0;
    std::uint64_t used = 0;
  };
  // The texture of a text (rasterised on first use, then cached).
  const Texture& texture(const std::string& key, const std::string& markup, bool whole_line_bold, float size_px,
                         float max_width_px, TextAlign align);
  void draw_texture(unsigned id, float x, float y, float w, float h, const Rgb& colour, float alpha, int fb_w,
                    int fb_h);
  void evict();

  unsigned program_ = 0, vao_ = 0, vbo_ = 0, white_ = 0;
  int u_fb_ = -1, u_colour_ = -1, u_tex_ = -1;
  void* measure_surface_ = nullptr;  // cairo_surface_t, 1x1, for measuring
  void* measure_ = nullptr;          // cairo_t on it
  std::string family_;
  std::unordered_map<std::string, Texture> cache_;
  std::uint64_t clock_ = 0;
};

}  // namespace plm
