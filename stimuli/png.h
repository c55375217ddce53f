#pragma once
// PNG files of raw RGB pixels (the experiment's screenshots, plain motion maps).
// Figures are drawn by the plotting module (plot/), not here.
#include <string>
#include <vector>

#include "stimuli/result.h"

namespace plm {

// Writes an 8-bit RGB image as PNG via stb_image_write.
//   rgb  #3*width*height bytes, row-major, top row first, R G B per pixel
// Fails (InputError naming the path) on bad sizes or when the file cannot be written.
Status write_png_rgb(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb);

}  // namespace plm
