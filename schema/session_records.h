#pragma once
// The records of a session, as every storage engine keeps them
// (schema/session_storage.h): the session row, the planned screens, the trial
// attempts, the events and the pre-session check's rows. Columns and units:
// schema/migrations/001_initial.sql and docs/session-database.md.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace plm::schema {

enum class SessionStatus { running, completed, aborted, crashed };
const char* to_string(SessionStatus s);
// The stored text back (anything unknown reads as running: the writer is the schema layer).
inline SessionStatus parse_status(const std::string& s) {
  if (s == "completed") return SessionStatus::completed;
  if (s == "aborted") return SessionStatus::aborted;
  if (s == "crashed") return SessionStatus::crashed;
  return SessionStatus::running;
}

struct SessionInfo {
  std::string uuid;
  std::string participant;
  std::string demographics_json;  // "" when none
  std::string started_at;         // ISO 8601 UTC
  std::string ended_at;           // "" while running
  SessionStatus status = SessionStatus::running;
  long long seed = 0;
  std::string design;             // "random" | "balanced"
  std::string config_json;
  std::string mode;               // "window" | "headless" | "replay"
  std::string observer_json;      // "" for a person
  std::string software_version;
  std::string gl_vendor, gl_renderer;  // "" when headless
  int screen_width = 0, screen_height = 0;
  double refresh_hz = 0.0;
  std::string stimulus_set_name;
  std::string stimulus_set_hash;
  std::string walkers_json;       // JSON array of walker metadata
  // Counterbalancing across participants (schema version 3; see
  // experiment/counterbalance.h): all unset when the session was not counterbalanced.
  std::optional<int> participant_index;  // 0-based, in the study's participant list or count
  std::string counterbalancing;          // the scheme ("latin_square"); "" = none
  std::optional<long long> study_seed;   // the seed every plan of the study derives from
  std::optional<long long> plan_seed;    // derived: the seed the participant's group's screens came from
  std::optional<int> position_rotation;  // Latin-square row: position p of the group's plan shown at (p + r) mod 4
  // Read only (not a column): the distinct attempt.responder values of its
  // attempts, sorted ("person", "replay", "simulated"); empty before any attempt.
  std::vector<std::string> responders;
};

// Screen positions, in this order everywhere.
enum Position { top_left = 0, top_right = 1, bottom_left = 2, bottom_right = 3 };

struct PlannedScreen {
  int slot = 0;
  bool practice = false;
  std::array<std::string, 4> walkers;  // by Position
  std::array<double, 4> phases{};      // start phase, fraction of a cycle in [0,1)
};

enum class Outcome { answered, timeout, aborted };
const char* to_string(Outcome o);
inline Outcome parse_outcome(const std::string& s) {
  if (s == "timeout") return Outcome::timeout;
  if (s == "aborted") return Outcome::aborted;
  return Outcome::answered;
}

struct AttemptRecord {
  bool practice = false;
  int trial = 0;     // 1-based
  int attempt = 0;   // 1-based within the trial
  int slot = 0;
  std::array<std::string, 4> walkers;
  std::array<double, 4> phases{};
  Outcome outcome = Outcome::answered;
  std::string chosen_1, chosen_2;             // walker ids, answered only
  std::optional<double> onset_s;              // session clock
  std::optional<double> first_click_s;        // from onset
  std::optional<double> second_click_s;       // from onset
  std::string input_method;                   // "mouse" | "keyboard" | "simulated" | ""
  std::string responder;                      // who answered: "person" | "simulated" | "replay" ("" = unknown)
  int frames_drawn = 0, frames_dropped = 0;
  std::optional<double> longest_frame_s;
  std::string ended_at;                       // ISO 8601 UTC
};

struct EventRecord {
  double t_s = 0;
  std::string at, kind, detail;
};

// One row of the pre-session check (experiment/system_check.h) as stored at
// the start of a session (schema version 4, table session_check).
struct CheckRecord {
  std::string at;                // ISO 8601 UTC of the measurement
  std::string name, measured;    // e.g. "refresh_rate", "59.94 Hz over 2.0 s (...)"
  std::optional<double> value;   // the measured number, in `unit`
  std::string unit;
  std::string threshold;
  std::string result;            // "pass" | "fail" | "n/a"
};

}  // namespace plm::schema
