#include "stimuli/png.h"

#include <algorithm>
#include <cmath>

// stb is header-only; keep its functions private to this file so no other
// library that also embeds stb_image_write can clash with ours at link time.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace plm {

Status write_png_rgb(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb) {
  if (width <= 0 || height <= 0)
    return InputError{path, "", "image size " + std::to_string(width) + "x" + std::to_string(height) + " is empty"};
  if (rgb.size() != static_cast<size_t>(3) * width * height)
    return InputError{path, "", "pixel buffer holds " + std::to_string(rgb.size()) + " bytes, expected " +
                                    std::to_string(3ull * width * height)};
  if (!stbi_write_png(path.c_str(), width, height, 3, rgb.data(), 3 * width))
    return InputError{path, "", "cannot write PNG file"};
  return Ok{};
}

std::vector<unsigned char> encode_png_rgb(int width, int height, const std::vector<unsigned char>& rgb) {
  std::vector<unsigned char> out;
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(3) * width * height) return out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* o = static_cast<std::vector<unsigned char>*>(ctx);
    o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  stbi_write_png_to_func(sink, &out, width, height, 3, rgb.data(), 3 * width);
  return out;
}

std::array<unsigned char, 3> colormap(double t) {
  // Nine samples of matplotlib's viridis (perceptually uniform, dark at 0),
  // linearly interpolated in between.
  static const double kStops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                      {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                      {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  if (!(t >= 0.0)) t = 0.0;  // also catches NaN
  if (t > 1.0) t = 1.0;
  const double x = t * 8.0;
  const int i = std::min(7, static_cast<int>(x));
  const double a = x - i;
  std::array<unsigned char, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<unsigned char>(std::lround((1 - a) * kStops[i][k] + a * kStops[i + 1][k]));
  return c;
}

}  // namespace plm
