#include "plot/ticks.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "plot/html.h"

namespace plm::plot {
namespace {

double nice_step(double span, int target, bool integer) {
  const double raw = span / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  return integer ? std::max(1.0, std::round(step)) : step;
}

std::pair<double, double> widen(double lo, double hi) {
  if (!(hi > lo)) return {lo - 0.5, lo + 0.5};
  return {lo, hi};
}

}  // namespace

std::vector<Tick> nice_ticks(double lo, double hi, int target, bool integer) {
  std::tie(lo, hi) = widen(lo, hi);
  const double step = nice_step(hi - lo, target, integer);
  // Decimals: enough for the step (0.25 needs 2), never an exponent.
  int decimals = 0;
  while (decimals < 8 && std::fabs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6)
    ++decimals;
  const std::string format = "%." + std::to_string(decimals) + "f";
  std::vector<Tick> ticks;
  const double eps = step * 1e-6;
  for (double v = std::ceil((lo - eps) / step) * step; v <= hi + eps; v += step) {
    const double clean = std::fabs(v) < eps ? 0.0 : v;
    ticks.push_back({clean, fmt(clean, format.c_str())});
  }
  return ticks;
}

std::pair<double, double> nice_range(double lo, double hi, int target, bool integer) {
  std::tie(lo, hi) = widen(lo, hi);
  const double step = nice_step(hi - lo, target, integer);
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

}  // namespace plm::plot
