#include "schema/tidy_trials.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace plm::schema {

const char* const kTidyColumns =
    "session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,"
    "chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames";

namespace {

using Answers = nlohmann::ordered_json;

// The stored answers, in their stored order; null when absent or not an object.
Answers parse_answers(const std::string& text) {
  if (text.empty()) return nullptr;
  Answers j = Answers::parse(text, nullptr, false);
  return j.is_object() ? j : Answers(nullptr);
}

// RFC 4180 quoting, only where needed.
void field(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) out += c == '"' ? std::string_view("\"\"") : std::string_view(&c, 1);
  out += '"';
}

void ms(std::string& out, float seconds) {
  if (seconds < 0) return;
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", static_cast<double>(seconds) * 1000.0);
  out += b;
}

// A demographic answer as a cell: text as it is, numbers and booleans as JSON
// writes them (34, 1.5, true), no answer (null) empty.
std::string cell(const Answers& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

}  // namespace

std::vector<std::string> demographic_fields(const std::vector<const SessionInfo*>& sessions) {
  std::vector<std::string> out;
  for (const SessionInfo* s : sessions) {
    const Answers a = parse_answers(s->demographics_json);
    if (!a.is_object()) continue;
    for (auto it = a.begin(); it != a.end(); ++it)
      if (std::find(out.begin(), out.end(), it.key()) == out.end()) out.push_back(it.key());
  }
  return out;
}

TidyTable::TidyTable(std::vector<std::string> demographic_fields) : fields_(std::move(demographic_fields)) {}

std::string TidyTable::header() const {
  std::string h = kTidyColumns;
  h += ",practice,session_status,input_method";
  for (const auto& f : fields_) {
    h += ',';
    field(h, kDemographicPrefix + f);
  }
  return h + "\n";
}

void TidyTable::begin_session(const SessionInfo& s) {
  session_ = &s;
  values_.assign(fields_.size(), "");
  const Answers a = parse_answers(s.demographics_json);
  if (!a.is_object()) return;
  for (size_t k = 0; k < fields_.size(); ++k) {
    auto it = a.find(fields_[k]);
    if (it != a.end()) values_[k] = cell(*it);
  }
}

void TidyTable::append(std::string& out, const TidyAttempt& a) const {
  if (!session_) return;
  field(out, session_->uuid);
  out += ',';
  field(out, session_->participant);
  out += ',' + std::to_string(a.trial) + ',' + std::to_string(a.attempt) + ',' + to_string(a.outcome);
  for (int k = 0; k < 4; ++k) out += ',', field(out, a.walkers[size_t(k)]);
  out += ',';
  field(out, a.chosen_1);
  out += ',';
  field(out, a.chosen_2);
  // A timeout has no response: its times stay empty.
  const bool timed_out = a.outcome == Outcome::timeout;
  out += ',';
  if (!timed_out) ms(out, a.second_click_s);
  out += ',';
  if (!timed_out) ms(out, a.first_click_s);
  out += ',' + std::to_string(a.frames_dropped) + ',' + (a.practice ? "1" : "0") + ',' + to_string(session_->status) +
         ',';
  field(out, a.input_method);
  for (const auto& v : values_) {
    out += ',';
    field(out, v);
  }
  out += '\n';
}

std::string tidy_session_csv(const SessionInfo& s, const std::vector<AttemptRecord>& attempts) {
  TidyTable t(demographic_fields({&s}));
  std::string out = t.header();
  t.begin_session(s);
  for (const AttemptRecord& r : attempts) {
    TidyAttempt a;
    a.practice = r.practice;
    a.trial = r.trial;
    a.attempt = r.attempt;
    a.outcome = r.outcome;
    for (int k = 0; k < 4; ++k) a.walkers[size_t(k)] = r.walkers[size_t(k)];
    // As plm-analyze reads a session (analysis/session_loader.cpp): the pair of
    // an answered attempt, times in single precision.
    if (r.outcome == Outcome::answered) a.chosen_1 = r.chosen_1, a.chosen_2 = r.chosen_2;
    a.first_click_s = r.first_click_s ? static_cast<float>(*r.first_click_s) : -1.f;
    a.second_click_s = r.second_click_s ? static_cast<float>(*r.second_click_s) : -1.f;
    a.frames_dropped = r.frames_dropped;
    a.input_method = r.input_method;
    t.append(out, a);
  }
  return out;
}

}  // namespace plm::schema
