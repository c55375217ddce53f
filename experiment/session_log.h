#pragma once
// The AttemptSink that writes to a session database: each attempt and event
// is committed in its own transaction before record()/event() returns.
#include "experiment/trial_scheduler.h"
#include "schema/session_db.h"

namespace plm::experiment {

// Every attempt is stamped with who answered it in this run (`responder`:
// "person", "simulated" or "replay"), since a resumed session may change it.
class SessionLog : public AttemptSink {
 public:
  SessionLog(schema::SessionDb& db, std::string responder) : db_(db), responder_(std::move(responder)) {}
  Status record(const schema::AttemptRecord& a) override {
    schema::AttemptRecord r = a;
    r.responder = responder_;
    return db_.append_attempt(r);
  }
  Status event(const schema::EventRecord& e) override { return db_.append_event(e); }

 private:
  schema::SessionDb& db_;
  std::string responder_;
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
