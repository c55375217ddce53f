#pragma once
// One participant's running session in plm-serve: the lab's TrialScheduler
// on the session's plan, writing through the lab's SessionLog into the
// session database, driven by what the browser reports instead of a window.
//
// The scheduler's clock is the session clock of the record. It advances by
// the browser's reports: a fixation lasts fixation_s, a trial runs from its
// onset by the page's own click and frame times (so response times are the
// page's event.timeStamp differences), and the scheduler decides every
// outcome (answer, timeout at the limit) and records it before the reply.
//
// Idempotent: an attempt id seen before, or a report of a trial attempt the
// record already holds (a retry after a lost reply, also across a server
// restart), gets the recorded answer again and commits nothing.
// Thread-safe: every call holds the session's mutex.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "serve/api_reply.h"
#include "serve/attempt_report.h"
#include "serve/online_config.h"
#include "serve/session_store.h"

namespace plm::serve {

// What the admin's progress counts of one session.
struct SessionSummary {
  schema::SessionStatus status = schema::SessionStatus::running;
  int answered = 0, timeouts = 0;  // real (not practice) attempts
  std::vector<double> rt_s;        // response times of the answered real trials
};
SessionSummary summarise(schema::SessionStatus status, const std::vector<schema::AttemptRecord>& attempts);

// The page's display, as it measured it (recorded in the session row).
struct BrowserDisplay {
  int width = 0, height = 0;  // screen pixels
  double refresh_hz = 0;      // estimated from animation frames; 0 = unknown
  std::string renderer;       // the WebGL renderer string, as reported
};

class OnlineSession {
 public:
  OnlineSession(OpenedSession opened, const OnlineConfig& online, const BrowserDisplay& display);
  ~OnlineSession();
  OnlineSession(const OnlineSession&) = delete;
  OnlineSession& operator=(const OnlineSession&) = delete;

  // The screen to show now (a trial comes with the fixation to show before it).
  ApiReply screen();
  // Leaves a message screen (instructions, practice explanation, break) when
  // `screen_id` names the current one; otherwise changes nothing. Answers the screen now.
  ApiReply proceed(const std::string& screen_id);
  // Feeds one reported attempt to the scheduler; answers the recorded attempt
  // (200), or 409 when it is not the trial attempt being shown.
  ApiReply submit(const AttemptReport& report);
  // The server stops (or evicts the session): a running session is recorded
  // as aborted (resumable), with event server_stop and `detail`.
  void stop(const std::string& detail = "plm-serve stopped");
  // Records an event the page reported (serve/page_events.h) at the session
  // clock now, `detail` completed with the screen shown; 409 once ended.
  ApiReply page_event(const std::string& kind, nlohmann::json detail);
  SessionSummary summary();
  bool finished();

 private:
  struct Core;
  using Key = std::tuple<bool, int, int>;  // practice, trial, attempt
  void advance_fixation();
  nlohmann::json screen_json();
  nlohmann::json answer_json(const schema::AttemptRecord& r, const std::string& attempt_id) const;
  void feed(const AttemptReport& report);
  void after_attempt();
  void finish();
  std::string screen_id() const;

  std::mutex m_;
  std::unique_ptr<Core> core_;  // released (file closed, lock dropped) when the session ends
  OnlineConfig online_;
  experiment::StudyConfig config_;
  double now_ = 0;             // the scheduler's clock
  double refresh_period_s_;    // from the page's estimate (60 Hz when unknown)
  std::string fixation_text_;  // of the fixation before the trial shown
  std::map<std::string, nlohmann::json> answers_;  // by attempt id
  std::map<Key, schema::AttemptRecord> recorded_;
  std::vector<schema::AttemptRecord> attempts_;     // everything recorded, for the summary
  schema::SessionStatus status_ = schema::SessionStatus::running;
  nlohmann::json end_;  // the end screen once finished
};

}  // namespace plm::serve
