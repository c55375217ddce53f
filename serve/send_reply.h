#pragma once
// An API reply written into an HTTP response: its status and JSON body,
// never cached (the answers hold session state). Internal to plm-serve.
#include "serve/api_reply.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace plm::serve {

inline void send_reply(httplib::Response& res, const ApiReply& r) {
  res.status = r.status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(r.body.dump(), "application/json");
}

}  // namespace plm::serve
