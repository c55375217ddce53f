#pragma once
// Demographics: the fields a study asks each participant (study configuration
// key `demographics`), and the check of a filled-in answer set. Shared by every
// way answers arrive: the in-window participant form (experiment/gl/, which
// builds its inputs from DemographicField and calls check_demographic_field /
// check_demographics while the participant types), a headless or simulated
// session (the observer file's `demographics` key, or `plm-experiment
// --demographics FILE.json`), and the session database, which stores
// demographics_json() in `session.demographics` (docs/plm-experiment.md).
//
// Answers are a JSON object, field name -> value: a string for text and
// choice fields, a number for number fields, null (or the key left out) for
// no answer, which a required field refuses.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stimuli/json_reader.h"
#include "stimuli/result.h"

namespace plm::experiment {

enum class FieldKind { text, number, choice };
const char* to_string(FieldKind k);

struct DemographicField {
  std::string name;   // JSON key and CSV column (demo_<name>): a letter, then letters, digits, '_'
  std::string label;  // what the form shows
  FieldKind kind = FieldKind::text;
  double min = -std::numeric_limits<double>::infinity();  // number: the accepted range
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> options;  // choice: the accepted values, in the order shown
  bool required = false;             // no answer is refused
};

// Text answers longer than this (bytes) are refused.
inline constexpr size_t kMaxTextAnswer = 500;

// The default fields: age (number, 18-120), gender (choice), handedness
// (left / right / ambidextrous), vision (normal / corrected-to-normal /
// other); all optional.
std::vector<DemographicField> default_demographic_fields();

// Reads the study configuration's `demographics` array (field specs) through
// `config`'s reader: an absent key keeps `out`; errors name the key
// ("study.json:key demographics[1].options: ...").
void read_demographic_fields(JsonObjectReader& config, const std::string& key, std::vector<DemographicField>& out);
nlohmann::json to_json(const std::vector<DemographicField>& fields);

// What is wrong with one answer ("" when it is acceptable; null = no answer),
// e.g. "expected a number in [18, 120], found 7".
std::string check_demographic_field(const DemographicField& field, const nlohmann::json& value);

struct FieldProblem {
  std::string field;    // the field name (or the unknown key)
  std::string message;  // what is wrong
};
// Every problem of an answer set: a value check_demographic_field refuses, a
// required field without an answer, a key that names no field.
std::vector<FieldProblem> check_demographics(const nlohmann::json& answers,
                                             const std::vector<DemographicField>& fields);

// The answers as `session.demographics` stores them: an object with every
// configured field in the configured order (null where not answered). Call
// only with answers check_demographics accepts.
std::string demographics_json(const nlohmann::json& answers, const std::vector<DemographicField>& fields);

// Checks answers read from `file` (under `prefix`: "demographics." in an
// observer file, "" in a --demographics file) and makes the stored JSON; the
// first problem is the error: "demo.json:key age: expected a number in [18, 120], found 7".
Result<std::string> validated_demographics(const nlohmann::json& answers, const std::vector<DemographicField>& fields,
                                           const std::string& file, const std::string& prefix = "");

// Reads a --demographics FILE.json (a JSON object of answers) with the strict
// JSON reader and checks it.
Result<std::string> load_demographics(const std::string& path, const std::vector<DemographicField>& fields);

}  // namespace plm::experiment
