#include "serve/serve_app.h"

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <thread>

#include "schema/pg_session_db.h"
#include "serve/gzip_body.h"
#include "serve/http_api.h"
#include "serve/secret.h"
#include "serve/stimulus_payload.h"
#include "stimuli/procedural_walker.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace plm::serve {
namespace fs = std::filesystem;
namespace {

int bad(std::ostream& err, const std::string& line) {
  err << "plm-serve: " << line << "\n";
  return 2;
}

// The session folder: created when missing (its parent must exist), and writable.
std::optional<std::string> session_folder_problem(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec) && !fs::create_directory(dir, ec))
    return dir + ": cannot create the session folder: " + ec.message();
  if (!fs::is_directory(dir, ec)) return dir + ": not a folder (--db names the folder of the session databases)";
  const fs::path probe = fs::path(dir) / (".plm-serve-probe-" + std::to_string(getpid()));
  { std::ofstream f(probe); if (!f) return dir + ": the session folder is not writable"; }
  fs::remove(probe, ec);
  return std::nullopt;
}

// --db: a postgresql:// URL names the database of every session (reachable,
// its schema brought to this build's, as several servers may share it); else the folder.
std::optional<std::string> session_storage_problem(const std::string& db) {
  if (!schema::is_postgresql_url(db)) return session_folder_problem(db);
  if (auto s = schema::PgSessionDb::prepare(db); !s) return "--db " + s.error().to_string();
  return std::nullopt;
}

// --web, else the installed client beside the binary, else the source tree's.
std::string web_root(const ServeOptions& o) {
  if (!o.web_dir.empty()) return o.web_dir;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "plm" / "web";
    if (fs::exists(installed / "index.html", ec)) return installed.string();
  }
  return PLM_SERVE_SOURCE_WEB_DIR;
}

// Each session holds its database and lock open: allow as many files as the system lets us.
void raise_file_limit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) == 0 && r.rlim_cur < r.rlim_max) {
    r.rlim_cur = r.rlim_max;
    setrlimit(RLIMIT_NOFILE, &r);
  }
}

// SIGINT/SIGTERM stop the server from a thread of their own (a handler may
// not call into the server). Call before any other thread starts: they inherit the mask.
sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a client that hangs up is an error on its socket, not the end of the server
  return set;
}

// Evicts idle sessions and forgets idle client addresses, a few times per idle time, until stopped.
class Sweeper {
 public:
  Sweeper(SessionRegistry& registry, RateLimiter& limiter, double idle_s)
      : idle_(std::chrono::duration_cast<SessionRegistry::Clock::duration>(std::chrono::duration<double>(idle_s))),
        period_(std::clamp(idle_ / 4, SessionRegistry::Clock::duration(std::chrono::milliseconds(100)),
                           SessionRegistry::Clock::duration(std::chrono::seconds(10)))),
        thread_([this, &registry, &limiter] { run(registry, limiter); }) {}
  ~Sweeper() {
    {
      std::lock_guard<std::mutex> g(m_);
      stopping_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  void run(SessionRegistry& registry, RateLimiter& limiter) {
    std::unique_lock<std::mutex> lk(m_);
    while (!cv_.wait_for(lk, period_, [this] { return stopping_; })) {
      lk.unlock();
      registry.evict_idle(idle_);
      limiter.forget_idle();
      lk.lock();
    }
  }
  SessionRegistry::Clock::duration idle_, period_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;  // last: starts once the rest is set
};

struct Loaded {
  StudyContext study;
  std::optional<std::string> admin_token;
  std::string web;
};

// Everything the options name, checked before the port is opened; the error line.
std::optional<std::string> load(const ServeOptions& o, Loaded& l) {
  if (o.db_dir.empty()) return "--db DIR is required (see --help)";
  auto set = open_stimulus_set(o.stimuli);
  if (!set) return set.error().to_string();
  l.study.set = std::move(*set);
  if (!o.config_path.empty()) {
    auto c = experiment::load_study_config(o.config_path);
    if (!c) return c.error().to_string();
    l.study.config = *c;
    auto online = load_online_config(o.config_path);
    if (!online) return online.error().to_string();
    l.study.online = *online;
  }
  l.study.config_path = o.config_path.empty() ? "defaults" : o.config_path;
  if (auto p = session_storage_problem(o.db_dir)) return *p;
  l.study.dir = o.db_dir;
  if (!o.admin_token_file.empty()) {
    auto t = read_admin_token(o.admin_token_file);
    if (!t) return t.error().to_string();
    l.admin_token = *t;
  }
  l.web = web_root(o);
  std::error_code ec;
  if (!fs::exists(fs::path(l.web) / "index.html", ec)) return l.web + ": no index.html (--web names the client's folder)";
  return std::nullopt;
}

}  // namespace

bool parse_listen(const std::string& text, ListenAddress& out) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return false;
  std::string host = text.substr(0, colon), port = text.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos) return false;
  const int p = std::stoi(port);
  if (p > 65535) return false;
  if (host.front() == '[') {
    if (host.back() != ']' || host.size() < 3) return false;
    host = host.substr(1, host.size() - 2);
    if (host.find_first_not_of("0123456789abcdefABCDEF:.") != std::string::npos) return false;
  } else if (host != "localhost" && host.find_first_not_of("0123456789.") != std::string::npos) {
    return false;
  }
  out = {host, p};
  return true;
}

int run_serve(const ServeOptions& o, std::ostream& out, std::ostream& err) {
  ListenAddress addr;
  if (!parse_listen(o.listen, addr))
    return bad(err, "--listen " + o.listen + ": expected HOST:PORT, e.g. 127.0.0.1:8080 (port 0-65535)");
  if (o.threads < 1 || o.threads > 1024) return bad(err, "--threads: expected 1 to 1024");
  if (!(o.idle_timeout_s >= 1 && o.idle_timeout_s <= 7 * 86400))
    return bad(err, "--idle-timeout: expected 1 to 604800 seconds");
  if (!(o.session_rate >= 0 && o.session_rate <= 1e6)) return bad(err, "--session-rate: expected 0 to 1000000 per minute");
  Loaded l;
  if (auto e = load(o, l)) return bad(err, *e);
  const sigset_t stop_signals = block_stop_signals();
  raise_file_limit();

  SessionRegistry registry(l.study);
  registry.scan_folder();
  RateLimiter session_starts(o.session_rate, o.session_rate);
  const std::string stimuli = stimulus_payload(l.study.set, l.study.config).dump();
  ApiContext ctx{registry, public_study_json(l.study.online, l.study.config.time_limit_s, l.study.config.trials),
                 stimuli, l.admin_token, l.web, &session_starts, gzip_body(stimuli)};
  httplib::Server server;
  const int threads = o.threads;
  server.new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
  install_api(server, ctx);
  const int port = addr.port == 0 ? server.bind_to_any_port(addr.host) : (server.bind_to_port(addr.host, addr.port) ? addr.port : -1);
  if (port <= 0) return bad(err, "--listen " + o.listen + ": cannot listen there (address in use or not this machine's)");

  std::optional<Sweeper> sweeper;
  sweeper.emplace(registry, session_starts, o.idle_timeout_s);
  std::atomic<bool> listening_done{false};
  std::thread stopper([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    // Until listen returns: a stop that comes before listening began would be lost.
    while (!listening_done.load()) {
      server.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string shown_host = addr.host.find(':') != std::string::npos ? "[" + addr.host + "]" : addr.host;
  out << "plm-serve: listening on http://" << shown_host << ":" << port << "/ (stimuli " << l.study.set.name << ", "
      << l.study.set.walkers.size() << " walkers; sessions in " << schema::mask_password(o.db_dir) << ")" << std::endl;
  const bool ok = server.listen_after_bind();
  listening_done.store(true);
  // Wake the stopper if the server ended on its own (else the signal stays pending, blocked).
  pthread_kill(stopper.native_handle(), SIGTERM);
  stopper.join();
  sweeper.reset();
  registry.stop_all();
  out << "plm-serve: stopped; running sessions recorded as aborted (a participant's next visit resumes them)" << std::endl;
  return ok ? 0 : 1;
}

}  // namespace plm::serve
