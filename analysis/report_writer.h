#pragma once
// The outputs of plm-analyze: matrix.json and its CSVs (the contract of
// DESIGN.md), summary.json with everything, the PNG figures and report.html.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "analysis/inclusion.h"
#include "analysis/study.h"
#include "analysis/study_analysis.h"
#include "stimuli/result.h"

namespace plm::analysis {

// One analysed study: what was read, what counted, what was computed.
struct AnalysedStudy {
  const Study& study;
  const Selection& selection;
  const StudyAnalysis& analysis;
  const InclusionOptions& inclusion;
  const AnalysisOptions& options;
};

// matrix.json: walkers, labels, difference/shown/chosen (null = missing),
// triangle_inequality, pca, kmeans, sessions, plus stimulus set and reliability.
nlohmann::json matrix_json(const AnalysedStudy& s);
// summary.json: inputs, exclusions, coverage, triangle failures, PCA, k-means,
// reliability, bootstrap intervals, MDS, the per-participant table.
nlohmann::json summary_json(const AnalysedStudy& s);

// A square matrix as CSV: header "walker,<ids...>", one row per walker; NaN
// (missing) is an empty cell.
std::string matrix_csv(const std::vector<std::string>& ids, const Eigen::MatrixXd& m);

// The report as one self-contained HTML page (figures embedded as data URIs).
//   figures_png  the PNG bytes of heatmap, membership, mds and rt histogram
std::string report_html(const AnalysedStudy& s, const std::vector<std::vector<unsigned char>>& figures_png);

// Writes matrix.json, difference.csv, shown.csv, chosen.csv, summary.json,
// heatmap.png, membership.png, mds.png, rt_histogram.png and report.html into
// `out_dir` (created when missing).
Status write_outputs(const std::string& out_dir, const AnalysedStudy& s);

// Standard base64 of bytes (for data URIs).
std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace plm::analysis
