#pragma once
// Running the real plm-serve from a test: a child process on a free loopback
// port (port 0, read back from its first line), an HTTP client, and a
// simulated participant that answers through the API with one of the lab's
// simulated observers, retrying as the browser client does.
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/observer.h"
#include "process.h"
#include "schema/session_db.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace serve_test {

namespace fs = std::filesystem;

inline std::string bin_dir() {
  const char* d = std::getenv("PLM_BIN_DIR");
  return d ? d : PLM_BINARY_DIR;
}
inline std::string serve_exe() { return bin_dir() + "/serve/plm-serve"; }
inline std::string analyze_exe() { return bin_dir() + "/analysis/plm-analyze"; }

inline std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A fresh folder per test (ctest runs tests in parallel): pid and name in it.
inline std::string temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("plm-serve-test-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A study file: the paper's study with a fixed seed and Prolific's parameters.
inline std::string write_study(const std::string& dir, int trials = 63, const std::string& extra = "") {
  const std::string p = dir + "/study.json";
  write_file(p, "{\"trials\": " + std::to_string(trials) + ", \"fixation_s\": 1.0, " + extra +
                    "\"online\": {\"completion_code\": \"C0MPL3TE\", "
                    "\"completion_url\": \"https://app.prolific.com/submissions/complete?cc=C0MPL3TE\"}}");
  return p;
}

class ServerProcess {
 public:
  ServerProcess(std::string dir, std::vector<std::string> args) : dir_(std::move(dir)), args_(std::move(args)) {}
  ~ServerProcess() { kill_now(SIGKILL); }

  // Starts plm-serve (port 0 the first time, then the same port) and waits for its line.
  bool start() {
    const std::string listen = "127.0.0.1:" + std::to_string(port_);
    std::vector<std::string> a = args_;
    a.insert(a.end(), {"--listen", listen});
    ++runs_;
    out_ = dir_ + "/serve-" + std::to_string(runs_) + ".out";
    err_ = dir_ + "/serve-" + std::to_string(runs_) + ".err";
    pid_ = proc::spawn(serve_exe(), a, out_, err_);
    return proc::poll_until([&] { return parse_port() || exited(); }, 20.0) && port_ > 0 && !exited();
  }
  // Sends `sig`, waits, returns the exit code (128 + signal when killed).
  int kill_now(int sig) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, sig);
    const int rc = proc::wait_exit(pid_);
    pid_ = -1;
    return rc;
  }
  // A reference: a SimulatedParticipant keeps it and follows a restart's new port.
  const int& port() const { return port_; }
  std::string stderr_text() const { return read_file(err_); }
  std::string stdout_text() const { return read_file(out_); }

 private:
  bool parse_port() {
    const std::string s = read_file(out_);
    const std::string key = "listening on http://127.0.0.1:";
    const size_t at = s.find(key);
    if (at == std::string::npos) return false;
    port_ = std::atoi(s.c_str() + at + key.size());
    return port_ > 0;
  }
  bool exited() {
    int status = 0;
    return pid_ <= 0 || waitpid(pid_, &status, WNOHANG) == pid_ ? (pid_ = -1, true) : false;
  }
  std::string dir_, out_, err_;
  std::vector<std::string> args_;
  pid_t pid_ = -1;
  int port_ = 0, runs_ = 0;
};

struct HttpReply {
  int status = 0;  // 0: no answer (connection refused, reset, timed out)
  nlohmann::json body;
};

inline HttpReply to_reply(const httplib::Result& r) {
  HttpReply h;
  if (!r) return h;
  h.status = r->status;
  h.body = nlohmann::json::parse(r->body, nullptr, false);
  return h;
}

inline httplib::Client client(int port) {
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(2, 0);
  c.set_read_timeout(10, 0);
  return c;
}

inline HttpReply post(int port, const std::string& path, const nlohmann::json& body) {
  auto c = client(port);
  return to_reply(c.Post(path.c_str(), body.dump(), "application/json"));
}
inline HttpReply get(int port, const std::string& path, const httplib::Headers& h = {}) {
  auto c = client(port);
  return to_reply(c.Get(path.c_str(), h));
}

// Bytes straight to the socket (no client library normalising the path or
// body), the status code of the answer, 0 when none.
int raw_request(int port, const std::string& request);

// The page's clock of a simulated participant: ms, increasing.
struct Acknowledged {
  bool practice;
  int trial, attempt;
  std::string outcome, chosen_1, chosen_2;
};

// Answers a whole session through the API as the browser client does:
// message screens are left, each trial answered by the observer with times
// on a page clock, each attempt posted with retry until acknowledged; on an
// unknown token (a restarted server) the session is started again, on 409 the
// screen is fetched again.
class SimulatedParticipant {
 public:
  SimulatedParticipant(std::string id, plm::experiment::SimulatedObserver observer, const int& port)
      : id_(std::move(id)), observer_(std::move(observer)), port_(port) {}

  // Runs until the end screen or `max_attempts` acknowledged attempts; false on a give-up.
  bool run(int max_attempts = 1 << 30);
  const std::vector<Acknowledged>& acknowledged() const { return acked_; }
  const nlohmann::json& end_screen() const { return end_; }
  int duplicates_seen() const { return duplicates_; }
  std::string token() const { return token_; }
  // How many requests got no answer (server down) and were retried.
  int retries() const { return retries_; }
  // Think time between a trial's answer and the next request, so a test can act mid-session.
  void set_pause_ms(int ms) { pause_ms_ = ms; }
  // Wall-clock milliseconds of every request the server answered (load tests, benchmarks).
  const std::vector<double>& latencies_ms() const { return latencies_ms_; }
  // Of those, the session starts (POST /api/v1/sessions: creations and resumes).
  const std::vector<double>& start_latencies_ms() const { return start_latencies_ms_; }
  // Counts each acknowledged attempt in `*c` too (shared by many participants).
  void count_acknowledged_in(std::atomic<int>* c) { ack_counter_ = c; }

 private:
  bool start_session();
  HttpReply with_retry(const std::string& method, const std::string& path, const nlohmann::json& body);
  nlohmann::json attempt_report(const nlohmann::json& screen);
  HttpReply timed(const std::string& method, const std::string& path, const nlohmann::json& body);

  std::string id_;
  plm::experiment::SimulatedObserver observer_;
  const int& port_;
  std::string token_;
  nlohmann::json screen_, end_;
  std::vector<Acknowledged> acked_;
  double clock_ms_ = 1000;
  int counter_ = 0, duplicates_ = 0, retries_ = 0, pause_ms_ = 0;
  std::vector<double> latencies_ms_, start_latencies_ms_;
  std::atomic<int>* ack_counter_ = nullptr;
};

// ---- shared by the load test, the admin and equality tests and the benchmark ----

// The built-in stimulus set, generated once.
const plm::StimulusSet& default21_set();
// The lab's default21-style observer (experiment/observers/) with its own seed.
plm::experiment::SimulatedObserver style_observer(long long seed);
// A session file's attempts read through the schema layer (empty when unreadable).
std::vector<plm::schema::AttemptRecord> recorded_attempts(const std::string& db);
// Answered real (not practice) trials.
int answered_trials(const std::vector<plm::schema::AttemptRecord>& a);
// Acknowledged attempts missing from the record or recorded with another
// outcome or pair (0 = every acknowledged answer is stored as acknowledged).
int unrecorded(const std::vector<Acknowledged>& acked, const std::vector<plm::schema::AttemptRecord>& rec);
// Trial attempts recorded more than once.
int recorded_twice(const std::vector<plm::schema::AttemptRecord>& rec);
// The q-quantile (0..1) of `v` (nearest rank); 0 when empty.
double quantile(std::vector<double> v, double q);

}  // namespace serve_test
