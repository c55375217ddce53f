#pragma once
// A throw-away PostgreSQL cluster for tests and benchmarks: initdb and pg_ctl
// from Debian's postgresql package in a fresh temporary folder, listening only
// on a Unix socket in that folder (no TCP), trust authentication for the
// superuser `plm`, removed again by stop() or the destructor. As root (CI
// containers) the server runs as the `postgres` user, since PostgreSQL refuses
// to run as root.
//
//   PgCluster pg;
//   if (auto why = pg.start(); !why.empty()) GTEST_SKIP() << why;
//   run("plm-serve", {"--db", pg.url()});
#include <string>
#include <vector>

namespace plm::test {

class PgCluster {
 public:
  struct Options {
    int max_connections = 300;  // every running plm-serve session holds one
    bool fsync = true;          // durable commits, as a real server has them
  };
  PgCluster() : PgCluster(Options{}) {}
  explicit PgCluster(Options options) : options_(options) {}
  ~PgCluster() { stop(); }
  PgCluster(const PgCluster&) = delete;
  PgCluster& operator=(const PgCluster&) = delete;

  // The folder holding initdb, pg_ctl and postgres (pg_config --bindir, else
  // Debian's /usr/lib/postgresql/<newest>/bin); "" when PostgreSQL is not installed.
  static std::string bin_dir();

  // Creates and starts the cluster with a database `plm`. Returns "" on
  // success, else why not (a test skips with it when PostgreSQL is missing).
  std::string start();
  // postgresql:///DB?host=<socket folder>&port=<port>&user=plm
  std::string url(const std::string& database = "plm") const;
  // Creates another database (empty); false on failure.
  bool create_database(const std::string& name) const;
  // Restarts the server (pg_ctl -m fast restart: every connection is closed);
  // false on failure. The data stays.
  bool restart();
  // Stops the server at once (pg_ctl -m immediate) and removes the folder.
  void stop();
  bool running() const { return running_; }
  const std::string& folder() const { return dir_; }

 private:
  int run(const std::string& exe, const std::vector<std::string>& args, bool as_server_user) const;
  Options options_;
  std::string dir_, bin_;
  int port_ = 0;
  bool running_ = false;
};

}  // namespace plm::test
