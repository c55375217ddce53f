#pragma once
// PNG output for figures (motion maps) and a perceptually ordered colour map.
#include <array>
#include <string>
#include <vector>

#include "stimuli/result.h"

namespace plm {

// Writes an 8-bit RGB image as PNG via stb_image_write.
//   rgb  #3*width*height bytes, row-major, top row first, R G B per pixel
// Fails (InputError naming the path) on bad sizes or when the file cannot be written.
Status write_png_rgb(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb);

// The same image encoded as PNG in memory (for embedding in HTML reports);
// empty for an empty image or a buffer of the wrong size.
std::vector<unsigned char> encode_png_rgb(int width, int height, const std::vector<unsigned char>& rgb);

// A perceptually ordered colour map (viridis-like: dark violet → blue → green → yellow)
// for a value t in [0, 1] (clamped; NaN maps to 0). Returns R, G, B.
std::array<unsigned char, 3> colormap(double t);

}  // namespace plm
