#pragma once
// Colours of the figures: RGB in [0, 1], the viridis colour map for values and
// a categorical palette for groups (labels, clusters, components).
#include <string>

namespace plm::plot {

struct Rgb {
  double r = 0, g = 0, b = 0;  // each in [0, 1]
  bool operator==(const Rgb&) const = default;
};

// "#rrggbb", for SVG and HTML.
std::string hex(Rgb c);

// A perceptually ordered colour map (matplotlib's viridis: dark violet, blue,
// green, yellow) for t in [0, 1]; t is clamped and NaN maps to 0.
Rgb viridis(double t);

// The i-th colour of a palette that stays distinct in print and for the
// common colour-vision deficiencies (Okabe and Ito); cycles after 8.
Rgb palette(int i);

inline constexpr Rgb kBlack{0.1, 0.1, 0.1}, kGrey{0.55, 0.55, 0.55}, kLightGrey{0.88, 0.88, 0.88},
    kWhite{1, 1, 1}, kGreen{0.0, 0.62, 0.25}, kRed{0.84, 0.15, 0.15}, kBlue{0.16, 0.35, 0.85};

}  // namespace plm::plot
