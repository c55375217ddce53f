#include "stimuli/png.h"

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

}  // namespace plm
