#include "serve/admin_api.h"

#include <filesystem>

#include "schema/pg_connection.h"
#include "serve/admin_snapshot.h"
#include "serve/http_api.h"
#include "serve/secret.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>
#include "serve/send_reply.h"

namespace plm::serve {
namespace {

// 401 without credentials, 403 with wrong ones; the token is never logged or echoed.
bool admin_allowed(const ApiContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.admin_token) {
    send_reply(res, api_error(404, "admin_disabled", "no admin token configured (--admin-token-file)"));
    return false;
  }
  const std::string h = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  if (h.rfind(prefix, 0) != 0) {
    res.set_header("WWW-Authenticate", "Bearer");
    send_reply(res, api_error(401, "unauthorized", "admin token required (header Authorization: Bearer TOKEN)"));
    return false;
  }
  if (!constant_time_equal(h.substr(prefix.size()), *ctx.admin_token)) {
    send_reply(res, api_error(403, "forbidden", "wrong admin token"));
    return false;
  }
  return true;
}

nlohmann::json session_list_json(SessionRegistry& registry) {
  nlohmann::json list = nlohmann::json::array();
  for (const SessionListing& l : registry.list())
    list.push_back({{"participant", l.participant},
                    {"status", schema::to_string(l.summary.status)},
                    {"answered", l.summary.answered},
                    {"timeouts", l.summary.timeouts},
                    {"in_memory", l.in_memory}});
  return {{"sessions", list}};
}

void send_session_copy(const ApiContext& ctx, const std::string& participant, httplib::Response& res) {
  if (!is_participant_id(participant))
    return send_reply(res, api_error(400, "bad_participant", "participant: expected 1-64 letters, digits, _ or -"));
  std::string bytes;
  const auto unknown = [&] {
    send_reply(res, api_error(404, "unknown_participant", "participant: no session of " + participant));
  };
  if (schema::is_postgresql_url(ctx.registry.folder())) {
    auto copy = database_session_snapshot(ctx.registry.folder(), participant);
    if (!copy) return send_reply(res, api_error(500, "storage", "the session could not be copied: " + copy.error().message));
    if (!*copy) return unknown();
    bytes = std::move(**copy);
  } else {
    const std::string path = session_path(ctx.registry.folder(), participant);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return unknown();
    auto copy = session_snapshot(path);
    if (!copy) return send_reply(res, api_error(500, "storage", "the session could not be copied: " + copy.error().message));
    bytes = std::move(*copy);
  }
  res.set_header("Cache-Control", "no-store");
  res.set_header("Content-Disposition", "attachment; filename=\"" + participant + ".sqlite\"");
  res.set_content(std::move(bytes), "application/vnd.sqlite3");
}

}  // namespace

void install_admin_routes(httplib::Server& server, const ApiContext& ctx) {
  server.Get("/api/v1/admin/progress", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (admin_allowed(ctx, req, res)) send_reply(res, {200, ctx.registry.progress()});
  });
  server.Get("/api/v1/admin/sessions", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (admin_allowed(ctx, req, res)) send_reply(res, {200, session_list_json(ctx.registry)});
  });
  server.Get("/api/v1/admin/sessions/([^/]+)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (admin_allowed(ctx, req, res)) send_session_copy(ctx, req.matches[1], res);
  });
}

}  // namespace plm::serve
