// plm-serve: runs a study online (docs/plm-serve.md). Logic in
// serve/serve_app.cpp; this file parses arguments.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "plm/version.h"
#include "serve/serve_app.h"
#include "stimuli/cli_conventions.h"

static int run(int argc, char** argv) {
  plm::serve::ServeOptions o;
  CLI::App app{"plm-serve: run a forced-choice walking-perception study in participants' browsers (docs/plm-serve.md)"};
  app.set_version_flag("--version", std::string("plm-serve ") + plm::kVersion);
  app.add_option("--stimuli", o.stimuli, "stimulus-set file or built-in set name")->capture_default_str();
  app.add_option("--config", o.config_path, "study configuration JSON, with its `online` object")
      ->default_str("the paper's study");
  app.add_option("--db", o.db_dir, "folder of the session databases, one per participant (created if missing), or a postgresql:// URL of one database for every session");
  app.add_option("--listen", o.listen, "HOST:PORT to listen on (port 0: a free one, printed)")->capture_default_str();
  app.add_option("--admin-token-file", o.admin_token_file, "file holding the admin token (GET /api/v1/admin/progress)");
  app.add_option("--web", o.web_dir, "folder of the browser client")->default_str("the installed web/");
  app.add_option("--threads", o.threads, "request threads")->capture_default_str();
  app.add_option("--idle-timeout", o.idle_timeout_s, "seconds without a request before a session leaves memory (it resumes)")
      ->capture_default_str();
  app.add_option("--session-rate", o.session_rate, "session starts per minute per client address (0: no limit)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "plm-serve: " << plm::cli::usage_line(app, e, std::vector<std::string>(argv + 1, argv + argc))
              << " (see --help)\n";
    return 2;
  }
  return plm::serve::run_serve(o, std::cout, std::cerr);
}

// Last resort: an exception that escaped the validation at the boundaries is
// a bug, but the user still gets one line and exit 1, never an abort.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plm-serve: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "plm-serve: internal error\n");
  }
  return 1;
}
