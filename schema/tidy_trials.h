#pragma once
// The tidy trial table (docs/plm-analyze.md#export): one CSV row per trial
// attempt. This is the one writer of it, behind `plm-analyze export` (which
// reads many sessions) and the per-session CSV plm-experiment writes beside a
// completed session's database, so the two give the same bytes for a session.
//
// Columns: kTidyColumns (the contract, in this order), then practice,
// session_status and input_method, then one column per demographic field of
// the sessions (session.demographics), named kDemographicPrefix + field
// ("demo_age"), in the order the fields were first seen.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "schema/session_db.h"

namespace plm::schema {

// The fixed leading columns, in order.
extern const char* const kTidyColumns;
// The prefix of the demographic columns.
inline constexpr const char* kDemographicPrefix = "demo_";

// One attempt as the table needs it; the strings are views into the caller's data.
struct TidyAttempt {
  bool practice = false;
  int trial = 0, attempt = 0;
  Outcome outcome = Outcome::answered;
  std::array<std::string_view, 4> walkers;  // ids by screen position
  std::string_view chosen_1, chosen_2;      // empty unless answered
  // Seconds from onset, < 0 = none. Single precision, as plm-analyze holds
  // them: a time is written in ms with one decimal, which a float resolves.
  float first_click_s = -1, second_click_s = -1;
  int frames_dropped = 0;
  std::string_view input_method;
};

// The demographic fields of these sessions, in the order first seen (each
// session's answers in their stored order). A session without answers, or
// whose column is not a JSON object, adds none.
std::vector<std::string> demographic_fields(const std::vector<const SessionInfo*>& sessions);

class TidyTable {
 public:
  explicit TidyTable(std::vector<std::string> demographic_fields);
  // The header line (with its newline).
  std::string header() const;
  // Starts the rows of a session: its uuid, participant, status and answers.
  void begin_session(const SessionInfo& s);
  // Appends one row (with its newline) of the current session.
  void append(std::string& out, const TidyAttempt& a) const;

 private:
  std::vector<std::string> fields_;
  const SessionInfo* session_ = nullptr;
  std::vector<std::string> values_;  // the current session's demographic cells, by field
};

// The table of one session as its database holds it (its header included).
std::string tidy_session_csv(const SessionInfo& s, const std::vector<AttemptRecord>& attempts);

}  // namespace plm::schema
