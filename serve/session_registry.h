#pragma once
// The sessions of one plm-serve: participant -> running session, session
// token -> running session, and the progress over every session in the
// folder (those of earlier runs included). A token is the only handle a
// browser gets; it is random (serve/secret.h), never the participant id.
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "serve/online_session.h"
#include "serve/session_store.h"

namespace plm::serve {

class SessionRegistry {
 public:
  explicit SessionRegistry(const StudyContext& study) : study_(study) {}

  // Reads the summaries of the sessions already in the folder (read-only).
  // Files that are not readable session databases are skipped and counted.
  void scan_folder();
  // Creates or resumes the participant's session: 201 (new) or 200 (resumed)
  // {token, resumed, screen}, or the refusal. A participant whose session is
  // running here gets the same token again (a page reload). Creation is
  // serialised (one registry lock), which bounds how fast sessions start.
  ApiReply start(const SessionIds& ids, const BrowserDisplay& display);
  // The running (or finished in this run) session of a token; null when unknown.
  std::shared_ptr<OnlineSession> find(const std::string& token);
  // sessions started / running / completed / aborted, trials, timeouts, median RT.
  nlohmann::json progress();
  // Records every running session as aborted (the server stops).
  void stop_all();

 private:
  const StudyContext& study_;
  std::mutex m_;
  std::map<std::string, std::shared_ptr<OnlineSession>> by_token_;
  std::map<std::string, std::string> token_of_;         // participant -> token
  std::map<std::string, SessionSummary> earlier_;       // participant -> summary from the folder
  int unreadable_ = 0;
};

}  // namespace plm::serve
