#pragma once
// The cairo backend of Canvas: draws a figure into a PDF (vector) or a PNG
// (raster, at `scale` pixels per point), in memory.
#include <functional>
#include <string>
#include <vector>

#include "plot/canvas.h"

namespace plm::plot {

enum class CairoFormat { pdf, png };

// Calls `draw` on a page of width by height points and returns the file's
// bytes; a PNG is width·scale by height·scale pixels.
std::string cairo_render(CairoFormat format, double width, double height, double scale,
                         const std::function<void(Canvas&)>& draw);

// Encodes cols by rows cells as a PNG (one pixel per cell), for SVG's <image>.
std::string cells_png(int cols, int rows, const std::vector<Rgb>& rgb);

}  // namespace plm::plot
