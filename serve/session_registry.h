#pragma once
// The sessions of one plm-serve: participant -> running session, session
// token -> running session, and the progress over every session in the
// folder (those of earlier runs included). A token is the only handle a
// browser gets; it is random (serve/secret.h), never the participant id.
// Sessions idle longer than the idle time are evicted from memory (their
// database stays, recorded as aborted; the participant's next visit resumes
// it), so memory is bounded by the participants active within that time.
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "serve/online_session.h"
#include "serve/session_store.h"

namespace plm::serve {

// One line of the admin's session list.
struct SessionListing {
  std::string participant;
  SessionSummary summary;
  bool in_memory = false;  // running here (or ended in this run and not yet evicted)
};

class SessionRegistry {
 public:
  using Clock = std::chrono::steady_clock;
  explicit SessionRegistry(const StudyContext& study) : study_(study) {}
  // The session folder (--db).
  const std::string& folder() const { return study_.dir; }

  // Reads the summaries of the sessions already in the folder (read-only).
  // Files that are not readable session databases are skipped and counted.
  void scan_folder();  // a postgresql:// --db: the database's sessions (scan_database)
  // Creates or resumes the participant's session: 201 (new) or 200 (resumed)
  // {token, resumed, screen}, or the refusal. A participant whose session is
  // running here gets the same token again (a page reload). One
  // participant's starts (and eviction) are serialised by that participant's
  // lock; different participants' files are opened in parallel, and never
  // hold up the requests of sessions already running.
  ApiReply start(const SessionIds& ids, const BrowserDisplay& display);
  // The running (or finished in this run) session of a token; null when
  // unknown. Counts as activity of the session (it is not evicted).
  std::shared_ptr<OnlineSession> find(const std::string& token);
  // sessions started / running / completed / aborted / in memory, trials, timeouts, median RT.
  nlohmann::json progress();
  // Every participant's session, by participant id.
  std::vector<SessionListing> list();
  // Evicts the sessions without a request for longer than `idle`: a running
  // one is recorded as aborted (event server_stop, detail "idle ..."), its file
  // closed and its lock released; the token is forgotten. Returns how many.
  int evict_idle(Clock::duration idle, Clock::time_point now = Clock::now());
  // Records every running session as aborted (the server stops).
  void stop_all();

 private:
  void scan_database();
  struct Live {
    std::shared_ptr<OnlineSession> session;
    std::string participant;
    Clock::time_point last_used;
  };
  std::shared_ptr<OnlineSession> running_of(const std::string& participant, std::string& token);
  std::shared_ptr<std::mutex> opening_lock(const std::string& participant);
  const StudyContext& study_;
  // Opening and closing a participant's file (start, eviction) hold that
  // participant's lock (opening_, taken before m_), inside open_gate_ shared;
  // stop_all takes open_gate_ alone, so no file is being opened while every
  // session is stopped. The maps are guarded by m_ alone, held only briefly,
  // so the requests of running sessions (find) never wait for a file.
  std::shared_mutex open_gate_;
  std::mutex m_;
  std::map<std::string, std::shared_ptr<std::mutex>> opening_;  // participant -> its lock
  std::map<std::string, Live> by_token_;
  std::map<std::string, std::string> token_of_;    // participant -> token
  std::map<std::string, SessionSummary> earlier_;  // participant -> summary (folder, ended or evicted)
  int unreadable_ = 0;
};

}  // namespace plm::serve
