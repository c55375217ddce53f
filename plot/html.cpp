#include "plot/html.h"

#include <cmath>
#include <cstdio>

namespace plm::plot {

std::string html_escape(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, const char* format) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

std::string significant(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  if (v == 0) return "0";
  const int magnitude = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  if (magnitude < -4 || magnitude >= 6) return fmt(v, ("%." + std::to_string(digits - 1) + "e").c_str());
  const int decimals = std::max(0, digits - 1 - magnitude);
  const double unit = std::pow(10.0, magnitude - digits + 1);
  return fmt(std::round(v / unit) * unit, ("%." + std::to_string(decimals) + "f").c_str());
}

}  // namespace plm::plot
