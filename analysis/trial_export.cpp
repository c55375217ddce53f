#include "analysis/trial_export.h"

#include <cstdio>
#include <fstream>

namespace plm::analysis {

const char* const kTidyColumns =
    "session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,"
    "chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames";

namespace {

// RFC 4180 quoting, only where needed.
void field(std::string& out, const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  out += '"';
}

void ms(std::string& out, float seconds) {
  if (seconds < 0) return;
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", static_cast<double>(seconds) * 1000.0);
  out += b;
}

}  // namespace

std::string tidy_trials_csv(const Study& study) {
  std::string out = kTidyColumns;
  out += ",practice,session_status,input_method\n";
  for (const SessionEntry& s : study.sessions) {
    for (const AttemptRow& a : s.attempts) {
      field(out, s.info.uuid);
      out += ',';
      field(out, s.info.participant);
      out += ',' + std::to_string(a.trial) + ',' + std::to_string(a.attempt) + ',' + schema::to_string(a.outcome);
      for (int k = 0; k < 4; ++k) out += ',', field(out, study.walkers[a.walkers[k]].id);
      out += ',';
      if (a.chosen_1 >= 0) field(out, study.walkers[a.chosen_1].id);
      out += ',';
      if (a.chosen_2 >= 0) field(out, study.walkers[a.chosen_2].id);
      // A timeout has no response: its times stay empty.
      const bool timed_out = a.outcome == schema::Outcome::timeout;
      out += ',';
      if (!timed_out) ms(out, a.second_click_s);
      out += ',';
      if (!timed_out) ms(out, a.first_click_s);
      out += ',' + std::to_string(a.frames_dropped) + ',' + (a.practice ? "1" : "0") + ',' +
             schema::to_string(s.info.status) + ',';
      field(out, a.input_method);
      out += '\n';
    }
  }
  return out;
}

Status write_tidy_trials(const std::string& path, const Study& study) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return InputError{path, "", "cannot open for writing"};
  const std::string csv = tidy_trials_csv(study);
  f.write(csv.data(), static_cast<std::streamsize>(csv.size()));
  f.close();
  if (!f) return InputError{path, "", "cannot write"};
  return Ok{};
}

}  // namespace plm::analysis
