#include "plot/colour.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace plm::plot {

std::string hex(Rgb c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return b;
}

Rgb viridis(double t) {
  // Nine samples of viridis, linearly interpolated in between.
  static const double kStops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                      {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                      {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  if (!(t >= 0.0)) t = 0.0;  // also catches NaN
  t = std::min(t, 1.0);
  const double x = t * 8.0;
  const int i = std::min(7, static_cast<int>(x));
  const double a = x - i;
  auto mix = [&](int k) { return ((1 - a) * kStops[i][k] + a * kStops[i + 1][k]) / 255.0; };
  return {mix(0), mix(1), mix(2)};
}

Rgb palette(int i) {
  static const Rgb kOkabeIto[8] = {{0.0, 0.447, 0.698},   {0.835, 0.369, 0.0}, {0.0, 0.620, 0.451},
                                   {0.800, 0.475, 0.655}, {0.337, 0.706, 0.914}, {0.902, 0.624, 0.0},
                                   {0.941, 0.894, 0.259}, {0.3, 0.3, 0.3}};
  return kOkabeIto[((i % 8) + 8) % 8];
}

}  // namespace plm::plot
