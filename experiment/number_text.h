#pragma once
// A number as people read it in messages and reports: printf's %g (six
// significant digits, no trailing zeros).
#include <cstdio>
#include <string>

namespace plm::experiment {

inline std::string short_number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

}  // namespace plm::experiment
