#pragma once
// The participants' demographic answers (session.demographics, a JSON object
// per session; experiment/demographics.h) for the report: each participant's
// answers, and a summary per field over the counted participants, counts per
// value, or min / median / max when every answer is a number.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/study.h"

namespace plm::analysis {

struct Demographics {
  // The fields in the order first seen over the study's sessions (the tidy
  // export's demo_<field> columns, schema/tidy_trials.h).
  std::vector<std::string> fields;
  // Per participant: the answers of their first session that has any.
  std::map<std::string, nlohmann::ordered_json> answers;
};

Demographics study_demographics(const Study& study);

// A participant's answer as a table cell ("" when none).
std::string demographic_cell(const Demographics& d, const std::string& participant, const std::string& field);

// Per field over `participants`: {"kind": "number", "n", "missing", "min",
// "median", "max"} when every answer is a number, else {"kind": "counts",
// "n", "missing", "counts": {value: n}}; "missing" counts the participants
// without an answer.
nlohmann::json demographics_summary(const Demographics& d, const std::vector<std::string>& participants);

// One line per field for the report, e.g. "age: 24 answered, min 19, median
// 27.5, max 61" or "handedness: right 21, left 2, ambidextrous 1; 1 no answer".
std::vector<std::string> demographics_lines(const nlohmann::json& summary, const std::vector<std::string>& fields);

}  // namespace plm::analysis
