#pragma once
// The HTTP API of plm-serve, version 1 (docs/plm-serve.md, "API"), and the
// client's static files. Every body is JSON, checked by the strict reader
// before it reaches a session; every error is a JSON {"error", "message"}
// with a 4xx status (5xx only for storage failures).
//   GET  /api/v1/study                        the study as the page needs it before a session
//   GET  /api/v1/stimuli                      walkers' loop frames and the figure's capsules
//   POST /api/v1/sessions                     create or resume: {participant, study, session, display}
//   GET  /api/v1/sessions/{token}/screen      the screen to show now
//   POST /api/v1/sessions/{token}/proceed     leave a message screen: {screen_id}
//   POST /api/v1/sessions/{token}/attempts    one trial attempt (serve/attempt_report.h)
//   GET  /api/v1/admin/...                    Authorization: Bearer <admin token> (serve/admin_api.h)
//   GET  /, /<file>                           the web/ folder (serve/static_files.h)
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "serve/rate_limit.h"
#include "serve/session_registry.h"

namespace httplib {
class Server;
}

namespace plm::serve {

constexpr size_t kMaxBodyBytes = 64 * 1024;  // the largest attempt (4000 frames) fits; more is refused (413)

struct ApiContext {
  SessionRegistry& registry;
  nlohmann::json study;      // GET /api/v1/study
  std::string stimuli_json;  // GET /api/v1/stimuli, serialised once
  std::optional<std::string> admin_token;  // none: the admin endpoints answer 404
  std::string web_root;
  RateLimiter* session_starts = nullptr;  // POST /api/v1/sessions per client address; null = no limit
  std::string stimuli_gzip;  // stimuli_json compressed once (serve/gzip_body.h); "" = send it uncompressed
};

// Registers the routes, limits and headers on `server`; `ctx` must outlive it.
void install_api(httplib::Server& server, const ApiContext& ctx);

}  // namespace plm::serve
