#pragma once
// Shaping functions F of the metric toolkit (docs/definitions.md), applied per joint to a
// difference x >= 0 (radians, metres or m/s) after dividing by a scale s.
#include "metric/metric.h"

namespace plm {

// F(x / scale): squared (x/s)², Manhattan |x/s|, sigmoid (x/s)/(1 + x/s),
// power (x/s)ⁿ. scale > 0; n > 0 for power.
double shape(Shaping shaping, double x, double n = 1.0, double scale = 1.0);

}  // namespace plm
