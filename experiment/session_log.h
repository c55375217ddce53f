#pragma once
// The AttemptSink that writes to a session database: each attempt and event
// is committed in its own transaction before record()/event() returns.
#include "experiment/trial_scheduler.h"
#include "schema/session_db.h"

namespace plm::experiment {

class SessionLog : public AttemptSink {
 public:
  explicit SessionLog(schema::SessionDb& db) : db_(db) {}
  Status record(const schema::AttemptRecord& a) override { return db_.append_attempt(a); }
  Status event(const schema::EventRecord& e) override { return db_.append_event(e); }

 private:
  schema::SessionDb& db_;
};

// Keeps everything in memory (benchmarks, tests, dry runs).
class MemoryLog : public AttemptSink {
 public:
  Status record(const schema::AttemptRecord& a) override { attempts.push_back(a); return Ok{}; }
  Status event(const schema::EventRecord& e) override { events.push_back(e); return Ok{}; }
  std::vector<schema::AttemptRecord> attempts;
  std::vector<schema::EventRecord> events;
};

}  // namespace plm::experiment
