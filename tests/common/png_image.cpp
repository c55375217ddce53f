#include "png_image.h"

// stb is header-only; its implementation lives in this one file of the tests.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace plm_test {

Image load_png(const std::string& path) {
  Image im;
  int channels = 0;
  unsigned char* p = stbi_load(path.c_str(), &im.w, &im.h, &channels, 3);
  if (!p) return Image{};
  im.rgb.assign(p, p + size_t(im.w) * size_t(im.h) * 3);
  stbi_image_free(p);
  return im;
}

}  // namespace plm_test
