#include "pg_cluster.h"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

namespace plm::test {
namespace fs = std::filesystem;
namespace {

// The first line a command prints, "" when it fails.
std::string first_line_of(const char* command) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(command, "r"), pclose);
  if (!p) return "";
  char buf[4096];
  if (!std::fgets(buf, sizeof buf, p.get())) return "";
  std::string s = buf;
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

bool has_server(const std::string& dir) {
  std::error_code ec;
  return !dir.empty() && fs::exists(fs::path(dir) / "initdb", ec) && fs::exists(fs::path(dir) / "pg_ctl", ec) &&
         fs::exists(fs::path(dir) / "postgres", ec);
}

// PostgreSQL refuses to run as root: the server user then, if there is one.
const passwd* server_user() {
  if (geteuid() != 0) return nullptr;
  return getpwnam("postgres");
}

}  // namespace

std::string PgCluster::bin_dir() {
  const std::string from_config = first_line_of("pg_config --bindir 2>/dev/null");
  if (has_server(from_config)) return from_config;
  // Debian installs each major version side by side; the newest wins.
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/usr/lib/postgresql", ec))
    if (has_server((e.path() / "bin").string())) found.push_back((e.path() / "bin").string());
  if (found.empty()) return "";
  std::sort(found.begin(), found.end(), [](const std::string& a, const std::string& b) {
    return std::atoi(fs::path(a).parent_path().filename().c_str()) < std::atoi(fs::path(b).parent_path().filename().c_str());
  });
  return found.back();
}

int PgCluster::run(const std::string& exe, const std::vector<std::string>& args, bool as_server_user) const {
  const passwd* user = as_server_user ? server_user() : nullptr;
  const std::string log = dir_ + "/commands.log";
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    // The log is opened before privileges are dropped: root's file, the server user's output.
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    if (user && (setgroups(0, nullptr) != 0 || setgid(user->pw_gid) != 0 || setuid(user->pw_uid) != 0)) _exit(126);
    std::vector<char*> argv;
    std::string path = bin_ + "/" + exe;
    argv.push_back(path.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string PgCluster::start() {
  if (running_) return "";
  bin_ = bin_dir();
  if (bin_.empty()) return "PostgreSQL server binaries (initdb, pg_ctl) not found: apt-get install postgresql (scripts/setup)";
  if (geteuid() == 0 && !server_user()) return "running as root and there is no postgres user to run the server as";
  // A short path: the socket's full name must fit in 107 bytes.
  std::string tmpl = (fs::temp_directory_path() / "plm-pg-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) return "cannot make a temporary folder";
  dir_ = tmpl;
  if (const passwd* u = server_user()) {
    if (chown(dir_.c_str(), u->pw_uid, u->pw_gid) != 0) return "cannot hand " + dir_ + " to the postgres user";
  }
  // Distinct ports keep clusters of parallel tests apart even in a shared socket folder.
  port_ = 20000 + int(getpid() % 20000);
  const std::string data = dir_ + "/data";
  if (run("initdb", {"-D", data, "-U", "plm", "--auth=trust", "--no-sync", "-E", "UTF8", "--locale=C"}, true) != 0)
    return "initdb failed (see " + dir_ + "/commands.log)";
  const std::string opts = "-k " + dir_ + " -p " + std::to_string(port_) + " -c listen_addresses='' -c max_connections=" +
                           std::to_string(options_.max_connections) + " -c fsync=" + (options_.fsync ? "on" : "off");
  if (run("pg_ctl", {"-D", data, "-l", dir_ + "/server.log", "-o", opts, "-w", "-t", "60", "start"}, true) != 0)
    return "pg_ctl start failed (see " + dir_ + "/server.log)";
  running_ = true;
  if (!create_database("plm")) return "createdb plm failed (see " + dir_ + "/commands.log)";
  return "";
}

std::string PgCluster::url(const std::string& database) const {
  return "postgresql:///" + database + "?host=" + dir_ + "&port=" + std::to_string(port_) + "&user=plm";
}

bool PgCluster::create_database(const std::string& name) const {
  return running_ && run("createdb", {"-h", dir_, "-p", std::to_string(port_), "-U", "plm", name}, false) == 0;
}

bool PgCluster::restart() {
  return running_ && run("pg_ctl", {"-D", dir_ + "/data", "-m", "fast", "-w", "-t", "60", "restart"}, true) == 0;
}

void PgCluster::stop() {
  if (running_) run("pg_ctl", {"-D", dir_ + "/data", "-m", "immediate", "-w", "stop"}, true);
  running_ = false;
  if (!dir_.empty()) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    dir_.clear();
  }
}

}  // namespace plm::test
