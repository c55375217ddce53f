#pragma once
// The sessions of a study as read from their databases, in a compact form:
// walkers by index, one row per attempt.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "schema/session_db.h"

namespace plm::analysis {

struct WalkerInfo {
  std::string id;
  std::string label;  // "" when the set has none
};

// One attempt at a trial, walkers as indices into Study::walkers.
struct AttemptRow {
  bool practice = false;
  int trial = 0, attempt = 0;
  schema::Outcome outcome = schema::Outcome::answered;
  std::array<std::int16_t, 4> walkers{};  // by screen position
  std::int16_t chosen_1 = -1, chosen_2 = -1;  // -1 unless answered
  float first_click_s = -1, second_click_s = -1;  // from onset, seconds; < 0 = none
  int frames_dropped = 0;
  std::string input_method;
};

struct SessionEntry {
  std::string file;          // the database it was read from
  schema::SessionInfo info;  // walkers_json is kept only for the first session
  std::vector<AttemptRow> attempts;  // ordered by practice, trial, attempt
};

struct Study {
  std::string stimulus_set_hash, stimulus_set_name;
  std::vector<WalkerInfo> walkers;
  std::vector<SessionEntry> sessions;  // distinct by uuid, in input order
  std::vector<std::string> files;      // every database read, in order
  std::vector<std::string> warnings;   // e.g. a session given twice
};

}  // namespace plm::analysis
