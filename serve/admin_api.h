#pragma once
// The admin's part of the API (docs/plm-serve.md, "Admin"), every request
// with `Authorization: Bearer <admin token>` (compared in constant time;
// 401 without it, 403 when wrong, 404 when the server has no admin token):
//   GET /api/v1/admin/progress                 live counts over every session in the folder
//   GET /api/v1/admin/sessions                 one line per participant's session
//   GET /api/v1/admin/sessions/{participant}   a consistent copy of that session's database
// The page web/admin.html shows them; the token is typed into it and sent
// only in that header, never in a URL (the server logs no paths anyway).
namespace httplib {
class Server;
}

namespace plm::serve {

struct ApiContext;

// Registers the admin routes on `server`; `ctx` must outlive it.
void install_admin_routes(httplib::Server& server, const ApiContext& ctx);

}  // namespace plm::serve
