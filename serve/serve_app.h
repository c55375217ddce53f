#pragma once
// The plm-serve application: from parsed options to a running server, until
// SIGINT or SIGTERM. main.cpp only parses arguments and calls this.
#include <iosfwd>
#include <string>

namespace plm::serve {

struct ServeOptions {
  std::string stimuli = "default21";  // set file or built-in name
  std::string config_path;            // study file ("" = the defaults), with its `online` object
  std::string db_dir;                 // one session database per participant
  std::string listen = "127.0.0.1:8080";  // HOST:PORT; port 0 picks a free one (printed)
  std::string admin_token_file;       // "" = no admin endpoints
  std::string web_dir;                // the client's files ("" = installed or source web/)
  int threads = 64;                   // request threads (an open keep-alive connection holds one for up to 2 s)
  double idle_timeout_s = 1800;       // a session without a request this long leaves memory (its file stays)
  double session_rate = 60;           // session starts per minute per client address (burst as many); 0 = no limit
};

// HOST:PORT, with HOST an IPv4 address, "localhost" or a bracketed IPv6 address.
struct ListenAddress {
  std::string host;
  int port = 0;
};
bool parse_listen(const std::string& text, ListenAddress& out);

// Exit codes: 0 stopped by a signal (sessions recorded as aborted, resumable),
// 2 bad usage or input (one line on `err` naming the option or file), 1 the
// server failed while running.
int run_serve(const ServeOptions& o, std::ostream& out, std::ostream& err);

}  // namespace plm::serve
