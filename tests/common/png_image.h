#pragma once
// PNG files read back in tests (screenshots, figures): 8-bit RGB pixels.
#include <string>
#include <vector>

namespace plm_test {

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;  // #3*w*h bytes, top row first
  bool empty() const { return rgb.empty(); }
  const unsigned char* at(int x, int y) const { return &rgb[(size_t(y) * size_t(w) + size_t(x)) * 3]; }
};

// The image in `path` as RGB (an alpha channel is dropped); empty when the
// file is missing or not an image stb_image reads.
Image load_png(const std::string& path);

}  // namespace plm_test
