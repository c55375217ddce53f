#include "plot/cairo_canvas.h"

#include <cairo-pdf.h>
#include <cairo.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace plm::plot {
namespace {

// DejaVu Sans through fontconfig: the same face in every format, and the one
// the SVG names, so a viewer with DejaVu installed shows the same layout.
constexpr const char* kFace = "DejaVu Sans";

void set_font(cairo_t* cr, const Font& f) {
  cairo_select_font_face(cr, kFace, CAIRO_FONT_SLANT_NORMAL, f.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, f.size);
}

void set_colour(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// An image surface of the cells, one pixel each.
cairo_surface_t* cells_surface(int cols, int rows, const std::vector<Rgb>& rgb) {
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, cols, rows);
  cairo_surface_flush(img);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  auto byte = [](double v) { return static_cast<uint32_t>(std::lround(std::fmin(1.0, std::fmax(0.0, v)) * 255)); };
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Rgb& p = rgb[static_cast<size_t>(r) * cols + c];
      reinterpret_cast<uint32_t*>(data + static_cast<size_t>(r) * stride)[c] = byte(p.r) << 16 | byte(p.g) << 8 | byte(p.b);
    }
  cairo_surface_mark_dirty(img);
  return img;
}

class CairoCanvas final : public Canvas {
 public:
  explicit CairoCanvas(cairo_t* cr) : cr_(cr) {}
  void rect(double x, double y, double w, double h, Rgb fill) override {
    cairo_rectangle(cr_, x, y, w, h);
    set_colour(cr_, fill);
    cairo_fill(cr_);
  }
  void rect_outline(double x, double y, double w, double h, const Stroke& s) override {
    cairo_rectangle(cr_, x, y, w, h);
    stroke(s);
  }
  void polyline(const std::vector<Point>& pts, const Stroke& s) override {
    if (pts.size() < 2) return;
    cairo_move_to(cr_, pts[0].x, pts[0].y);
    for (size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr_, pts[i].x, pts[i].y);
    stroke(s);
  }
  void circle(double cx, double cy, double r, Rgb fill, Rgb edge) override {
    cairo_new_path(cr_);
    cairo_arc(cr_, cx, cy, r, 0, 2 * M_PI);
    set_colour(cr_, fill);
    cairo_fill_preserve(cr_);
    stroke({edge, 0.6, 0});
  }
  void text(double x, double y, const std::string& s, const Font& f, Anchor anchor, double degrees,
            Rgb colour) override {
    set_font(cr_, f);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    const double shift = anchor == Anchor::start ? 0 : anchor == Anchor::middle ? e.x_advance / 2 : e.x_advance;
    cairo_save(cr_);
    cairo_translate(cr_, x, y);
    cairo_rotate(cr_, -degrees * M_PI / 180);
    cairo_move_to(cr_, -shift, 0);
    set_colour(cr_, colour);
    cairo_show_text(cr_, s.c_str());
    cairo_restore(cr_);
  }
  void cells(double x, double y, double w, double h, int cols, int rows, const std::vector<Rgb>& rgb) override {
    if (cols <= 0 || rows <= 0) return;
    cairo_surface_t* img = cells_surface(cols, rows, rgb);
    cairo_save(cr_);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_clip(cr_);
    cairo_translate(cr_, x, y);
    cairo_scale(cr_, w / cols, h / rows);
    cairo_set_source_surface(cr_, img, 0, 0);
    // Nearest neighbour: cells are data, not a photograph to smooth.
    cairo_pattern_set_filter(cairo_get_source(cr_), CAIRO_FILTER_NEAREST);
    cairo_paint(cr_);
    cairo_restore(cr_);
    cairo_surface_destroy(img);
  }
  void clip(double x, double y, double w, double h) override {
    cairo_save(cr_);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_clip(cr_);
  }
  void unclip() override { cairo_restore(cr_); }

 private:
  void stroke(const Stroke& s) {
    set_colour(cr_, s.colour);
    cairo_set_line_width(cr_, s.width);
    if (s.dash > 0) cairo_set_dash(cr_, &s.dash, 1, 0);
    else cairo_set_dash(cr_, nullptr, 0, 0);
    cairo_stroke(cr_);
  }
  cairo_t* cr_;
};

}  // namespace

double text_width(const std::string& s, const Font& f) {
  // One small scratch context per thread; cairo contexts are not thread-safe.
  thread_local std::unique_ptr<cairo_surface_t, void (*)(cairo_surface_t*)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_A8, 4, 4), cairo_surface_destroy);
  thread_local std::unique_ptr<cairo_t, void (*)(cairo_t*)> cr(cairo_create(surface.get()), cairo_destroy);
  set_font(cr.get(), f);
  cairo_text_extents_t e;
  cairo_text_extents(cr.get(), s.c_str(), &e);
  return e.x_advance;
}

std::string cairo_render(CairoFormat format, double width, double height, double scale,
                         const std::function<void(Canvas&)>& draw) {
  std::string bytes;
  cairo_surface_t* surface =
      format == CairoFormat::pdf
          ? cairo_pdf_surface_create_for_stream(append, &bytes, width, height)
          : cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(std::ceil(width * scale)),
                                       static_cast<int>(std::ceil(height * scale)));
  cairo_t* cr = cairo_create(surface);
  if (format == CairoFormat::png) cairo_scale(cr, scale, scale);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  CairoCanvas canvas(cr);
  draw(canvas);
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (format == CairoFormat::png) cairo_surface_write_to_png_stream(surface, append, &bytes);
  cairo_surface_finish(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) throw std::runtime_error(std::string("cairo: ") + cairo_status_to_string(status));
  return bytes;
}

std::string cells_png(int cols, int rows, const std::vector<Rgb>& rgb) {
  std::string bytes;
  if (cols <= 0 || rows <= 0) return bytes;
  cairo_surface_t* img = cells_surface(cols, rows, rgb);
  cairo_surface_write_to_png_stream(img, append, &bytes);
  cairo_surface_destroy(img);
  return bytes;
}

}  // namespace plm::plot
