#include "serve/http_api.h"


#include <cmath>
#include <fstream>
#include <sstream>

#include "serve/admin_api.h"
#include "serve/page_events.h"
#include "serve/static_files.h"
#include "serve/gzip_body.h"
#include "stimuli/json_reader.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>
#include "serve/send_reply.h"

namespace plm::serve {
namespace {

const char* kTokenRoute = "/api/v1/sessions/([0-9a-f]{64})/";

void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message) {
  send_reply(res, api_error(status, code, message));
}

// The request's JSON body, or the reply refusing it.
std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res) {
  const std::string type = req.get_header_value("Content-Type");
  if (type.rfind("application/json", 0) != 0) {
    send_error(res, 415, "content_type", "expected Content-Type: application/json");
    return std::nullopt;
  }
  auto j = parse_json_text(req.body, "request");
  if (!j) {
    send_error(res, 400, "bad_json", j.error().to_string());
    return std::nullopt;
  }
  return *j;
}

void bounded_string(JsonObjectReader& r, const std::string& key, std::string& out, size_t max) {
  r.string(key, out);
  if (!r.failed() && out.size() > max) r.fail(key, "longer than " + std::to_string(max) + " bytes");
}

Result<std::pair<SessionIds, BrowserDisplay>> parse_start(const nlohmann::json& body) {
  if (!body.is_object()) return InputError{"request", "", "expected a JSON object"};
  SessionIds ids;
  BrowserDisplay d;
  JsonObjectReader r(body, "request");
  r.required("participant");
  r.string("participant", ids.participant);
  if (!r.failed() && !is_participant_id(ids.participant))
    r.fail("participant", "expected 1-64 letters, digits, _ or -");
  bounded_string(r, "study", ids.study, 256);
  bounded_string(r, "session", ids.session, 256);
  r.object("display", [&](JsonObjectReader& o) {
    o.integer("width", d.width, 0, 100000);
    o.integer("height", d.height, 0, 100000);
    o.number("refresh_hz", d.refresh_hz, 0, 1000);
    bounded_string(o, "renderer", d.renderer, 256);
  });
  if (auto e = r.finish()) return *e;
  return std::pair{ids, d};
}

Result<std::string> parse_proceed(const nlohmann::json& body) {
  if (!body.is_object()) return InputError{"request", "", "expected a JSON object"};
  std::string id;
  JsonObjectReader r(body, "request");
  r.required("screen_id");
  bounded_string(r, "screen_id", id, 128);
  if (auto e = r.finish()) return *e;
  return id;
}

// The session of the token in the path, or a 404 sent.
std::shared_ptr<OnlineSession> session_of(const ApiContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto s = ctx.registry.find(req.matches[1]);
  if (!s) send_error(res, 404, "unknown_session", "no such session (start it again with POST /api/v1/sessions)");
  return s;
}

void serve_static(const ApiContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (req.path.rfind("/api/", 0) == 0) return send_error(res, 404, "not_found", "no such API endpoint");
  auto f = resolve_static(ctx.web_root, req.path);
  if (!f) {
    res.status = 404;
    res.set_content("not found\n", "text/plain; charset=utf-8");
    return;
  }
  std::ifstream in(f->path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  res.set_header("Cache-Control", "no-cache");
  res.set_content(s.str(), f->content_type.c_str());
}

// Session starts per client address (serve/rate_limit.h): 429 with Retry-After beyond the limit.
bool within_rate(const ApiContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.session_starts) return true;
  const auto wait_s = ctx.session_starts->take(req.remote_addr);
  if (!wait_s) return true;
  res.set_header("Retry-After", std::to_string(int(std::ceil(*wait_s))));
  send_error(res, 429, "rate_limited", "too many sessions started from this address; try again later");
  return false;
}

void install_session_routes(httplib::Server& server, const ApiContext& ctx) {
  const std::string token = kTokenRoute;
  server.Post("/api/v1/sessions", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (!within_rate(ctx, req, res)) return;
    auto body = json_body(req, res);
    if (!body) return;
    auto start = parse_start(*body);
    if (!start) return send_error(res, 400, "bad_request", start.error().to_string());
    send_reply(res, ctx.registry.start(start->first, start->second));
  });
  server.Get(token + "screen", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (auto s = session_of(ctx, req, res)) send_reply(res, s->screen());
  });
  server.Post(token + "proceed", [&ctx](const httplib::Request& req, httplib::Response& res) {
    auto s = session_of(ctx, req, res);
    if (!s) return;
    auto body = json_body(req, res);
    if (!body) return;
    auto id = parse_proceed(*body);
    if (!id) return send_error(res, 400, "bad_request", id.error().to_string());
    send_reply(res, s->proceed(*id));
  });
  server.Post(token + "attempts", [&ctx](const httplib::Request& req, httplib::Response& res) {
    auto s = session_of(ctx, req, res);
    if (!s) return;
    auto body = json_body(req, res);
    if (!body) return;
    auto report = parse_attempt_report(*body);
    if (!report) return send_error(res, 400, "bad_request", report.error().to_string());
    send_reply(res, s->submit(*report));
  });
}

void install_limits(httplib::Server& server) {
  server.set_payload_max_length(kMaxBodyBytes);
  // A declared body over the limit is refused before it is read (httplib
  // alone would read and discard all of it first); chunked bodies are
  // bounded by the payload limit while they are read.
  server.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    const std::string length = req.get_header_value("Content-Length");
    if (length.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (length.size() <= 18 && length.find_first_not_of("0123456789") == std::string::npos &&
        std::stoull(length) <= kMaxBodyBytes)
      return httplib::Server::HandlerResponse::Unhandled;
    res.set_header("Connection", "close");
    send_error(res, 413, "too_large", "request body over " + std::to_string(kMaxBodyBytes) + " bytes");
    return httplib::Server::HandlerResponse::Handled;
  });
  // One server per port: without SO_REUSEPORT (httplib's default) a second
  // plm-serve on the same port fails instead of sharing its connections.
  server.set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.set_read_timeout(10, 0);
  server.set_write_timeout(10, 0);
  // An idle keep-alive connection holds a request thread: release it soon.
  server.set_keep_alive_timeout(2);
  server.set_default_headers({{"X-Content-Type-Options", "nosniff"},
                              {"Referrer-Policy", "no-referrer"},
                              {"X-Frame-Options", "DENY"},
                              {"Content-Security-Policy",
                               "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'; base-uri 'none'"}});
  // Statuses set without a body (413, unmatched routes) still answer JSON.
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string code = "http_" + std::to_string(res.status);
    res.set_content(api_error(res.status, code, "request refused (HTTP " + std::to_string(res.status) + ")").body.dump(),
                    "application/json");
  });
  // A bug must not take the server down or show internals.
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    send_error(res, 500, "internal", "internal error");
  });
}

}  // namespace

void install_api(httplib::Server& server, const ApiContext& ctx) {
  install_limits(server);
  server.Get("/api/v1/study", [&ctx](const httplib::Request&, httplib::Response& res) { send_reply(res, {200, ctx.study}); });
  server.Get("/api/v1/stimuli", [&ctx](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    res.set_header("Vary", "Accept-Encoding");
    // The body compressed at start-up. The charset parameter keeps
    // cpp-httplib from compressing it again per request (it compresses only
    // the bare "application/json"): brotli took 26 s of CPU a page load.
    if (!ctx.stimuli_gzip.empty() && accepts_gzip(req.get_header_value("Accept-Encoding"))) {
      res.set_header("Content-Encoding", "gzip");
      res.set_content(ctx.stimuli_gzip, "application/json; charset=utf-8");
    } else {
      res.set_content(ctx.stimuli_json, "application/json; charset=utf-8");
    }
  });
  install_session_routes(server, ctx);
  install_page_event_route(server, ctx);  // POST .../events (serve/page_events.h)
  install_admin_routes(server, ctx);
  server.Get(".*", [&ctx](const httplib::Request& req, httplib::Response& res) { serve_static(ctx, req, res); });
}

}  // namespace plm::serve
