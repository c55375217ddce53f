#pragma once
// Seconds elapsed on the steady clock: the timings fits and tables report.
#include <chrono>

namespace plm {

inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace plm
