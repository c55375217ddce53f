#pragma once
// The outputs of plm-analyze: matrix.json and its CSVs (the contract of
// docs/plm-analyze.md), summary.json with everything, the figures (SVG, PDF, PNG) and
// report.html, each with the run's provenance.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "analysis/inclusion.h"
#include "analysis/study.h"
#include "analysis/study_analysis.h"
#include "plot/provenance.h"
#include "stimuli/result.h"

namespace plm::analysis {

// One analysed study: what was read, what counted, what was computed.
struct AnalysedStudy {
  const Study& study;
  const Selection& selection;
  const StudyAnalysis& analysis;
  const InclusionOptions& inclusion;
  const AnalysisOptions& options;
  const plot::Provenance* provenance = nullptr;  // recorded in every output when given
};

// The provenance of this run: the tool, build, command line, time, host, every
// database read (with its SHA-256) and the seeds drawn from --seed.
plot::Provenance study_provenance(const Study& st, const AnalysisOptions& o, int argc, const char* const* argv);

// matrix.json: walkers, labels, difference/shown/chosen (null = missing),
// triangle_inequality, pca, kmeans, sessions, plus stimulus set and reliability.
nlohmann::json matrix_json(const AnalysedStudy& s);
// summary.json: inputs, exclusions, coverage, triangle failures, PCA, k-means,
// reliability, bootstrap intervals, MDS, the per-participant table.
nlohmann::json summary_json(const AnalysedStudy& s);

// A square matrix as CSV: header "walker,<ids...>", one row per walker; NaN
// (missing) is an empty cell.
std::string matrix_csv(const std::vector<std::string>& ids, const Eigen::MatrixXd& m);

// One figure of the report: its file stem ("heatmap"), caption and PNG bytes.
struct ReportFigure {
  std::string stem, caption, png;  // png: file bytes, 2 pixels per point
  double width = 0;                // points; shown as that many CSS pixels (sharp on 2x screens)
};

// The report as one self-contained HTML page (figures embedded as data URIs).
std::string report_html(const AnalysedStudy& s, const std::vector<ReportFigure>& figures);

// The "Methods" paragraph of the report, from the data: participants,
// sessions, trials, exclusions, design, time limit, the triangle fraction with
// its null, reliability and the clustering method. Plain text a lab can edit.
std::string methods_text(const AnalysedStudy& s);

// Writes matrix.json, difference.csv, shown.csv, chosen.csv, summary.json, the
// figures heatmap, membership, mds, rt_histogram and coverage (each .svg, .pdf
// and .png) and report.html into `out_dir` (created when missing).
Status write_outputs(const std::string& out_dir, const AnalysedStudy& s);

}  // namespace plm::analysis
