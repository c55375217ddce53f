#pragma once
// The figures of a fit, as charts of the plotting module (plot/figure.h):
// predicted against perceived D per cell, the choice model's calibration and
// each cell's weights per group with their bootstrap intervals.
#include "metric/fit_table.h"
#include "plot/figure.h"

namespace plm {

// The unit of a component's differences: "rad", "m" or "m/s".
const char* component_unit(Component k);

// Model (x, calibrated to D) against perceived D (y) over the fitted pairs,
// with the identity line and the cell's r and RMSE.
plot::Chart scatter_chart(const FitTable& t, const FitCell& c);

// Choice model: predicted probability of the chosen pair (x, binned) against
// the observed choice rate (y), with the identity line.
plot::Chart calibration_chart(const FitCell& c);

// The cell's raw weights per weight group (one bar colour per component),
// with the bootstrap 95 % intervals when bootstrapped; groups left out carry
// no bar, groups not identified are marked "?" in their tick label.
plot::Chart weights_chart(const FitTable& t, const FitCell& c);

}  // namespace plm
