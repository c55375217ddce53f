#include "metric/shaping.h"

#include <cmath>

namespace plm {

double shape(Shaping shaping, double x, double n, double scale) {
  const double u = std::abs(x) / scale;
  switch (shaping) {
    case Shaping::squared: return u * u;
    case Shaping::manhattan: return u;
    case Shaping::sigmoid: return u / (1.0 + u);
    case Shaping::power: return u > 0 ? std::pow(u, n) : 0.0;
  }
  return u;
}

}  // namespace plm
