#include "serve/page_events.h"

#include <algorithm>
#include <chrono>

#include "serve/http_api.h"
#include "stimuli/json_reader.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>
#include "serve/send_reply.h"

namespace plm::serve {
namespace {

// A day of page time is far more than any session; more is a broken client.
constexpr double kMaxPageTimeMs = 86400.0 * 1000.0;

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ApiReply handle(const ApiContext& ctx, PageEventLimiter& limiter, const httplib::Request& req) {
  const std::string token = req.matches[1];
  auto session = ctx.registry.find(token);
  if (!session) return api_error(404, "unknown_session", "no such session (start it again with POST /api/v1/sessions)");
  if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0)
    return api_error(415, "content_type", "expected Content-Type: application/json");
  auto body = parse_json_text(req.body, "request");
  if (!body) return api_error(400, "bad_json", body.error().to_string());
  auto event = parse_page_event(*body);
  if (!event) return api_error(400, "bad_request", event.error().to_string());
  if (!limiter.take(token, monotonic_s()))
    return api_error(429, "rate_limited", "too many page events for this session; try again later");
  return session->page_event(event->kind, {{"t_ms", event->t_ms}});
}

}  // namespace

const std::vector<std::string>& page_event_kinds() {
  static const std::vector<std::string> kinds{"focus_lost",      "focus_gained",    "page_hidden",
                                              "page_visible",    "fullscreen_exit", "fullscreen_enter"};
  return kinds;
}

Result<PageEvent> parse_page_event(const nlohmann::json& body) {
  if (!body.is_object()) return InputError{"request", "", "expected a JSON object"};
  PageEvent e;
  JsonObjectReader r(body, "request");
  r.required("kind").required("t_ms");
  r.string("kind", e.kind);
  const auto& kinds = page_event_kinds();
  if (!r.failed() && std::find(kinds.begin(), kinds.end(), e.kind) == kinds.end())
    r.fail("kind", "expected one of focus_lost, focus_gained, page_hidden, page_visible, fullscreen_exit, "
                   "fullscreen_enter");
  r.number("t_ms", e.t_ms, 0, kMaxPageTimeMs);
  if (auto err = r.finish()) return *err;
  return e;
}

bool PageEventLimiter::take(const std::string& token, double now_s) {
  std::lock_guard<std::mutex> g(m_);
  auto [it, fresh] = buckets_.try_emplace(token);
  Bucket& b = it->second;
  if (fresh) b.at_s = now_s;
  b.tokens = std::min<double>(kPageEventBurst, b.tokens + (now_s - b.at_s) / kPageEventRefillS);
  b.at_s = now_s;
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

void install_page_event_route(httplib::Server& server, const ApiContext& ctx) {
  // One limiter per server; its buckets are per session token.
  auto limiter = std::make_shared<PageEventLimiter>();
  server.Post("/api/v1/sessions/([0-9a-f]{64})/events",
              [&ctx, limiter](const httplib::Request& req, httplib::Response& res) { send_reply(res, handle(ctx, *limiter, req)); });
}

}  // namespace plm::serve
