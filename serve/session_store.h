#pragma once
// Where online sessions live: one session database per participant in the
// --db folder (DIR/<participant>.sqlite, the lab's format, so plm-analyze DIR
// reads them), or every participant's session in one PostgreSQL database
// (--db postgresql://..., schema/pg_session_db.h, shared by several servers);
// created on the study's plan or resumed where it stopped, each held under a
// one-writer lock while plm-serve runs it (the lab's lock file, or the
// database's advisory lock).
#include <optional>
#include <string>
#include <vector>

#include "experiment/session_lock.h"
#include "experiment/study_config.h"
#include "experiment/trial_scheduler.h"
#include "schema/session_db.h"
#include "serve/online_config.h"
#include "stimuli/stimulus_set.h"

namespace plm::serve {

// The study every session of this server runs.
struct StudyContext {
  StimulusSet set;
  experiment::StudyConfig config;
  std::string config_path;  // names the study file in errors
  OnlineConfig online;
  std::string dir;  // the session folder (--db), or the postgresql:// URL of the database
};

// Who a session is for, from the study link's URL parameters.
struct SessionIds {
  std::string participant;     // also the file name: is_participant_id()
  std::string study, session;  // free text (recorded in the event "online_ids"), may be empty
};

// Participant ids name files: 1-64 of [A-Za-z0-9_-], as crowd platforms' ids are.
bool is_participant_id(const std::string& s);
// DIR/<participant>.sqlite
std::string session_path(const std::string& dir, const std::string& participant);

// A session database open for writing, with what the scheduler needs.
struct OpenedSession {
  std::optional<experiment::SessionLock> lock;
  std::optional<schema::SessionDb> db;
  schema::SessionInfo info;
  experiment::StudyConfig config;  // the session's own (a resumed one keeps its recorded configuration)
  std::vector<schema::PlannedScreen> plan;
  std::vector<schema::AttemptRecord> recorded;  // attempts before this run
  experiment::ResumePoint resume;
  double start_s = 0;  // session clock at this run's start
  bool resumed = false;
};

// Why a session could not be opened, as the API answers it.
struct OpenRefusal {
  int status = 500;  // 409 completed or used up, 403 not in the study's list, 500 storage
  std::string code, message;
};

struct OpenOutcome {
  std::optional<OpenedSession> session;
  std::optional<OpenRefusal> refusal;
};

// Creates the participant's session (plan from the study's design, seed and
// counterbalancing, exactly as plm-experiment draws it) or resumes the one in
// DIR or the database: a session left running is marked crashed first, as the
// lab runner does. Refused 409 `locked`: the participant's session is running
// in another process (a second plm-serve on the same folder or database).
// Refused: a completed session, one whose plan is used up, one recorded on
// another stimulus set or not by plm-serve.
OpenOutcome open_session(const StudyContext& study, const SessionIds& ids);

}  // namespace plm::serve
