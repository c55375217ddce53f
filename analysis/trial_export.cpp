#include "analysis/trial_export.h"

#include <fstream>

namespace plm::analysis {

std::string tidy_trials_csv(const Study& study) {
  std::vector<const schema::SessionInfo*> infos;
  for (const SessionEntry& s : study.sessions) infos.push_back(&s.info);
  schema::TidyTable table(schema::demographic_fields(infos));
  std::string out = table.header();
  for (const SessionEntry& s : study.sessions) {
    table.begin_session(s.info);
    for (const AttemptRow& a : s.attempts) {
      schema::TidyAttempt t;
      t.practice = a.practice;
      t.trial = a.trial;
      t.attempt = a.attempt;
      t.outcome = a.outcome;
      for (int k = 0; k < 4; ++k) t.walkers[size_t(k)] = study.walkers[size_t(a.walkers[size_t(k)])].id;
      if (a.chosen_1 >= 0) t.chosen_1 = study.walkers[size_t(a.chosen_1)].id;
      if (a.chosen_2 >= 0) t.chosen_2 = study.walkers[size_t(a.chosen_2)].id;
      t.first_click_s = a.first_click_s;
      t.second_click_s = a.second_click_s;
      t.frames_dropped = a.frames_dropped;
      t.input_method = a.input_method;
      table.append(out, t);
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
