#pragma once
// Output of a fit: table files, one metric file per cell, figures (SVG, PDF,
// PNG) and a self-contained report.html (images embedded as base64), each
// with the run's provenance.
#include <string>
#include <vector>

#include "metric/fit_table.h"

namespace plm::plot {
struct Provenance;
}

namespace plm {

// The fit's table as an HTML <table class="fit"> sortable by column: figures
// rounded to meaningful digits, the best cell's row highlighted, flags (a
// parameter at its bound, weights not identified, groups left out) as marks
// explained by the legend that follows the table.
std::string fit_table_html(const FitTable& t);

// The "Methods" paragraph of the fit, from the tables: walkers, pairs, trials,
// the fitting method with its starts and seed, cross-validation, bootstrap,
// the best cells and the noise ceiling. Plain text a lab can edit.
std::string fit_methods_text(const std::vector<const FitTable*>& tables);

// Writes into dir (created if needed): table.md, table.csv, table.json,
// metrics/<cell>.json, figures/scatter-<cell>.*, figures/weights-<cell>.*,
// figures/maps/<a>-<b>/*.* (for the most and least different perceived pairs,
// on one colour scale per map kind) and report.html; * = svg, pdf and png.
//   features    #walkers, as fitted (for the motion maps); may be empty
//   provenance  recorded in the report, the table JSON and every metric file; may be null
// With both methods' tables, the report puts them side by side; the choice
// table's files are choice-table.* and metrics/choice/<cell>.json.
Status write_fit_outputs(const std::vector<const FitTable*>& tables, const std::vector<WalkerFeatures>& features,
                         const std::string& dir, const plot::Provenance* provenance = nullptr);

}  // namespace plm
