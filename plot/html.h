#pragma once
// The small text helpers every report shares: HTML escaping and printf-style
// number formatting (base64 for data: URLs is stimuli/base64.h).
#include <string>
#include <string_view>

namespace plm::plot {

// Escapes & < > " and ' for HTML text and attribute values.
std::string html_escape(std::string_view s);


// `v` printed with a printf format holding one double conversion ("%.3f");
// "n/a" for NaN and infinities.
std::string fmt(double v, const char* format = "%.3f");

// `v` rounded to `digits` significant digits, without an exponent for
// everyday magnitudes (0.893857 -> "0.894", 1234.5 -> "1230"); "n/a" if not finite.
std::string significant(double v, int digits = 3);

}  // namespace plm::plot
