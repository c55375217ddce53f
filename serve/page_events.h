#pragma once
// Pauses the page reports (POST /api/v1/sessions/{token}/events): focus loss
// and return, the tab hidden and shown again, full screen left and entered,
// each with its page-clock time (performance.now(), milliseconds, the clock
// of the attempts' times). They are recorded as the session's events (the
// lab's `event` table: focus_lost and focus_gained as plm-experiment names
// them, page_hidden, page_visible, fullscreen_exit, fullscreen_enter), so a
// lab can leave out the trials a participant was away from.
//
//   {"kind": "focus_lost", "t_ms": 81234.5}  ->  200 {"kind", "t_s"}
//
// The event's detail is JSON {"t_ms", "screen_id"}: the page's time and the
// screen shown (its kind, trial and attempt). Unknown kinds and keys, times
// out of range: 400 naming the key. Each session may report a burst of
// kPageEventBurst events, then one per kPageEventRefillS seconds (a hidden
// tab toggling cannot fill the database): 429 beyond. 409 once the session
// has ended.
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stimuli/result.h"

namespace httplib {
class Server;
}

namespace plm::serve {

struct ApiContext;

constexpr int kPageEventBurst = 40;
constexpr double kPageEventRefillS = 2.0;

struct PageEvent {
  std::string kind;  // one of page_event_kinds()
  double t_ms = 0;   // page clock
};

const std::vector<std::string>& page_event_kinds();

// A request body checked: the event, or the error naming the key.
Result<PageEvent> parse_page_event(const nlohmann::json& body);

// Per-session token bucket: allows kPageEventBurst events at once, refilled
// at one per kPageEventRefillS seconds. Thread-safe.
class PageEventLimiter {
 public:
  // True when session `token` may record one more event at `now_s` (a
  // monotonic clock), taking it.
  bool take(const std::string& token, double now_s);

 private:
  struct Bucket {
    double tokens = kPageEventBurst;
    double at_s = 0;
  };
  std::mutex m_;
  std::map<std::string, Bucket> buckets_;
};

// Registers POST /api/v1/sessions/{token}/events on `server`.
void install_page_event_route(httplib::Server& server, const ApiContext& ctx);

}  // namespace plm::serve
