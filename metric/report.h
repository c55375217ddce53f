#pragma once
// Output of a fit: table files, one metric file per cell, scatter plots and a
// self-contained report.html (images embedded as base64).
#include <string>
#include <vector>

#include "metric/fit_table.h"

namespace plm {

// Scatter of predicted (x) against perceived (y) as an RGB image, w by h.
std::vector<unsigned char> scatter_rgb(const std::vector<double>& predicted, const std::vector<double>& perceived,
                                       int width, int height);

std::string base64(const std::string& bytes);

// Writes into dir (created if needed): table.md, table.csv, table.json,
// metrics/<cell>.json, figures/scatter-<cell>.png, figures/maps/*.png (for the
// most and least different perceived pairs) and report.html.
//   features  #walkers, as fitted (for the motion maps); may be empty
// With both methods' tables, the report puts them side by side; the choice
// table's files are choice-table.* and metrics/choice/<cell>.json.
Status write_fit_outputs(const std::vector<const FitTable*>& tables, const std::vector<WalkerFeatures>& features,
                         const std::string& dir);

}  // namespace plm
